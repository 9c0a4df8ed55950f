"""The closed loop on the nonlinear MuJoCo plant: the body's and the controller's halves
(:mod:`.runtime`), the loop batched over trials (:mod:`.closed_loop`), perturbations through
``xfrc_applied``, target jumps and sensory gates (:mod:`.perturbations`), and Li et al. 2018's
fixed infinite-horizon policy on the MJCF plants (:mod:`.li_mujoco`)."""
