"""dm-control task environments: the tasks declared suite-style (:mod:`.suite`), the registry
over them (:mod:`.registry`) and the environment they build (:mod:`.environment`)."""
