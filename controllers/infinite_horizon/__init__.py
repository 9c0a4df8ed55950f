r"""Infinite-horizon OFC with state-dependent (Weber-law) sensory noise and several delayed
modalities (Li, Mazzoni, Song & Qian 2018, eqs 2.1–2.13 and A.1–A.11; Phillis 1985).

Model (continuous time; β, γ_j, δ_s scalar and ω, ξ_s vector Wiener processes, independent)::

    dx    = (A x + B u) dt + Σ_i F_i x dβ_i + Σ_j Y_j u dγ_j + G dω              (2.1)
    dy_s  = C_s x_s dt + Z_s x_s dδ_s + D_s dξ_s,      s = 1..f                   (2.2)
    τ_s dx_s = (x - x_s) dt                 (low-pass delay; τ_s = None: x_s = x)  (2.3)
    dx̂*  = (A* x̂* + B* u) dt + K (dy* - C* x̂* dt),   u = -L x̂*                 (2.7, 2.8)
    J     = lim ⟨x̃'U x̃ + x'Q x + u'R u⟩,               x̃ = x - x̂                  (2.9)

with the starred (augmented) system x* = [x; x_1; ...; x_f] of eqs 2.4–2.6.

Modules::

    system       the starred system, eqs 2.1–2.6 (augment)
    operators    the extended closed loop (A.2), the generalized Lyapunov equations 2.12–2.13
                 on the Kronecker operator, the cost A.4–A.5 and the mean-square stability test
    start        the additive-noise (Riccati) start of the iteration and the diagnoses of its failure
    solver       the optimal stationary K and L (2.10–2.11 re-derived from A.10), the result type
    simulation   Euler–Maruyama trials of eqs 2.5–2.8, the expected path, gates and target jumps
"""

from .operators import (NotMeanSquareStable, generalized_lyapunov, lyapunov_operator, mean_square_radius,
                        steady_state)
from .simulation import SDETrials, expected_path, simulate_sde
from .solver import InfiniteHorizonPolicy, solve_infinite_horizon
from .system import augment

# the internals the tests check the derivation with, and the module constants
from .operators import _bars  # noqa: F401
from .simulation import DIVERGED  # noqa: F401
from .solver import _gains  # noqa: F401
from .start import START_SCALES  # noqa: F401

__all__ = ["InfiniteHorizonPolicy", "solve_infinite_horizon", "augment", "lyapunov_operator",
           "generalized_lyapunov", "mean_square_radius", "steady_state", "NotMeanSquareStable",
           "SDETrials", "simulate_sde", "expected_path"]
