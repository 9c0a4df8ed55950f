"""A registered task run as a batch of trials on MuJoCo into a result folder (:mod:`.task_run`,
``mjofc run``), and Diedrichsen 2007's pair as one recorded run (:mod:`.bimanual_record`)."""
