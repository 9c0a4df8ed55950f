"""A registered task run as a batch of trials on MuJoCo into a result folder (:mod:`.task_run`,
``mjofc run``)."""
