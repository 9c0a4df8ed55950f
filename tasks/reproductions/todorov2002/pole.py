"""Todorov & Jordan 2002, Sims 7–10 (Fig. 6): the telescopic "arm" on a vertical pole, the
pieces the four simulations share.

The plant is the MJCF telescopic pole (:mod:`mjofc.models.telescopic_pole`, Suppl. Fig. 1):
M point masses of 1 kg under gravity 9.8 m/s², single-joint elements k−1:k and double-joint
elements k−2:k, 10 N·s/m viscosity, 50 N/m elasticity, rest lengths 0.3 / 0.6 m, one
first-order 40-ms force filter per element, Δt = 10 ms. Its linearization with
``mjd_transitionFD`` is exact (the pole is linear; gravity is carried by the constant-1 state),
so the LQG problem built from it *is* the model, and ``--plant mujoco`` (Sim 7) runs the same
policy on MuJoCo in closed loop. Common parameters (Suppl. §2–3, as built by
:func:`mjofc.tasks.experiments.reaching.pole_targets`, reused here): sensors = the length, velocity and
force of every element with s.d. σs·[0.01 m, 0.1 m/s, 1 N], σs = 0.5; independent 50 %
multiplicative noise per actuator (σu = 0.5); no extra delay; R = r/T·I with r = 0.00002 and T
the number of time points; task error scale 1/(P + 2) for P positional constraints.

**Units of u.** The control u is MuJoCo's ``ctrl``: the commanded element force in newtons (the
actuator has unit DC gain, force' = (u − force)/τ). In T&J's discrete model u enters the filter
directly, f[t+1] = e^{−Δt/τ} f[t] + u[t], so their u is (1 − e^{−Δt/τ}) = 0.221 times ours.
The printed r = 0.00002 is on their u, so here R = r·0.221²/T·I (:data:`EFFORT_R`): the same
model. (With r on our ctrl instead, effort is 20 times dearer, and the mean end effector misses
the Sim 7 targets by 5–8 cm, the "unrealistic negative biases" the notes chose r to avoid; with
the conversion it misses them by 4–5 mm.) The multiplicative noise is relative (50 % of u) and
the same in both.

Time: index k of the N time points is at k·10 ms (k = 0 is the start), as in ``pole_targets``.

Sim 7 targets: P + 0.3, P + 0.3, P − 0.3, P (P = 0.3·M, the start height) at 250 / 500 /
750 / 1,000 ms, as printed in Suppl. §3. The first two offsets are equal, which may be a
misprint (an alternating P + 0.3, P − 0.3, … pattern is as plausible); the printed values are
used. No stopping cost ("stopping at the final target was not required"). Sims 8–10 build on
the same model.
"""

from __future__ import annotations

import numpy as np

from ....controllers.lqg import solve_finite_horizon
from ...experiments.reaching import pole_effort, pole_targets

# --- parameters (Suppl. §2–3) --------------------------------------------------------------
DT = 0.01                              # s
SIGMA = 0.5                            # σs = σu (Sims 7–10)
EFFORT_R = pole_effort(DT)             # r = 0.00002 on T&J's u, expressed on our ctrl; R = r/T·I
TARGET_TIMES = (0.25, 0.5, 0.75, 1.0)  # s (Sim 7)
TARGET_OFFSETS = (0.3, 0.3, -0.3, 0.0)  # m about P = 0.3·M, as printed


def processes(ctx):
    """Worker processes of a sweep: 1 (in this process) for ``--quick``, else all CPUs."""
    return 1 if ctx.quick else None


# --- build ---------------------------------------------------------------------------------
def pole(M: int, *, sigma: float = SIGMA):
    """The Sim 7 task on the MJCF pole (:func:`pole_targets`): model, LQG model, optimal policy."""
    return pole_targets(M, times=TARGET_TIMES, offsets=TARGET_OFFSETS, sigma=sigma, effort=EFFORT_R)


def level_rows(lqg, M: int) -> dict:
    """Rows E with E x = the absolute value of each level's variables (through MuJoCo sensors):
    ``"Frc"`` the element forces (2M − 1), ``"Jnt"`` the joint lengths X_1..X_M, ``"Trj"`` the
    end-effector height (1 row)."""
    elems = [f"single{k}" for k in range(1, M + 1)] + [f"double{k}" for k in range(2, M + 1)]
    return {"Frc": np.vstack([lqg.quantity(f"force_{e}") for e in elems]),
            "Jnt": np.vstack([lqg.quantity(f"len_single{k}") for k in range(1, M + 1)]),
            "Trj": lqg.quantity("hand_pos", [2])}


def target_steps() -> list[int]:
    """Time indices of the Sim 7 passage times (25, 50, 75, 100)."""
    return [int(round(t / DT)) for t in TARGET_TIMES]


# --- solve ---------------------------------------------------------------------------------
def solve(problem, Q, rtol=1e-10):
    """The optimal policy of ``problem`` with the cost ``Q`` (N, n, n) in place of its own."""
    return solve_finite_horizon(problem.A, problem.B, problem.H, Q, problem.R, problem.x1, problem.S1,
                                C=problem.C, sensor_cov=problem.sensor_cov, process_cov=problem.process_cov,
                                rtol=rtol)
