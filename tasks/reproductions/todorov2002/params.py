"""Parameters shared by Todorov & Jordan 2002's point-mass simulations (Fig. 1 aside: Sims 1–6).

Source: Suppl. §2–3. Δt = 10 ms; 1-kg point masses; second-order muscles τ1 = τ2 = 40 ms (two
printed first-order filters in series, :func:`mjofc.models.linear.tj_point_masses`); 4 steps of
extra sensory delay (50 ms in all); σs = σu = 0.4; effort r = 0.002, R = r/N·I; stopping
weights w_v = 0.1, w_f = 0.01 (:func:`mjofc.controllers.costs.stop_error`); task-error scale
1/(P + 2) for P positional constraints. Each simulation's own numbers are at the top of its
module.
"""

DT = 0.01                    # s
SIGMA_U = 0.4                # motor noise scale
SIGMA_S = 0.4                # sensory noise scale
DELAY_STEPS = 4              # extra delay: (4 + 1) × 10 ms = 50 ms
EFFORT_R = 0.002             # effort r; R = r / N
MUSCLE_TAU = (0.04, 0.04)    # s, τ1 = τ2
