"""Experiment builders: a plant, its LQG model, costs and a policy in one call, ready for the
closed loop — reaches (:mod:`.reaching`), Diedrichsen 2007's Euclidean model (:mod:`.diedrichsen`,
its stiffness fit :mod:`.stiffness_fit`) and bimanual pair (:mod:`.bimanual`, its field runs
and corrections :mod:`.bimanual_runs`)."""
