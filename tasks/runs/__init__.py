"""A registered task run as a batch of trials on MuJoCo into a result folder (:mod:`.task_run`,
``mjofc run``), a task over a grid of options into a table (:mod:`.sweep`, ``mjofc sweep``), and
Diedrichsen 2007's pair as one recorded run (:mod:`.bimanual_record`)."""
