"""Experiment builders: a plant, its LQG model, costs and a policy in one call, ready for the
closed loop — reaches (:mod:`.reaching`) and Diedrichsen 2007's bimanual pair
(:mod:`.bimanual`)."""
