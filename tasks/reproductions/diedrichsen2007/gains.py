"""Diedrichsen 2007, Suppl. S10: the optimal control gains, block-diagonal across the hands for
two cursors and coupled for one (``diedrichsen2007-gains``, both plants).

Build and solve the Euclidean model per cursor (:mod:`.euclidean`) or the MuJoCo pair
(:mod:`.pair`) → measure the between-hand blocks of L → plot (:mod:`.figures`) → the claims of
:func:`~.metrics.gains_claims`.
"""

from __future__ import annotations

from .. import reproduction
from .euclidean import gains_metrics as euclidean_gains_metrics
from .figures import gains_figure, gains_mujoco_figure
from .metrics import PLANTS, gains_claims
from .pair import gains_metrics as pair_gains_metrics

__all__ = ["gains"]


@reproduction("diedrichsen2007-gains", title="Control gains: independent vs coupled hands (Suppl. S10)",
              source="Diedrichsen 2007, Suppl. 'Derivation of the Optimal Control Policy'", trials=1,
              plants=PLANTS)
def gains(ctx):
    """Between-hand blocks of L[t] for one and two cursors (deterministic; ``trials`` unused).

    offdiag_gain_ratio: Frobenius norm of the between-hand blocks (left commands on right-hand
    states and vice versa) over that of the within-hand blocks, all time steps together. Per
    step (:func:`~.metrics.step_gain_metrics`): the one-cursor L_t without between-hand entries
    (the last 3 on the Euclidean model, 2 on the pair — the supplement's "all L_t have nonzero
    off-diagonal entries" is recorded as a departure, with its reason) and the smallest ratio
    before them.
    ``--plant mujoco``: the gains of the pair's LQG model, between-arm blocks being each arm's
    commands on the other arm's joint, muscle and sensory-filter states
    (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`); ``gains_mujoco.png`` shows the
    Euclidean and the MuJoCo block norms side by side.
    """
    if ctx.plant == "mujoco":
        metrics = pair_gains_metrics()
        gains_mujoco_figure(ctx, metrics)
    else:
        metrics = euclidean_gains_metrics()
        gains_figure(ctx)
    return metrics, gains_claims(metrics)
