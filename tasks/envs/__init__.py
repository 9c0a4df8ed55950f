"""dm-control task environments: the registry (:mod:`.registry`) and the task factories
declared suite-style over the experiment builders (:mod:`.suite`)."""
