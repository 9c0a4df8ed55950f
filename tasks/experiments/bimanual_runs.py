"""Diedrichsen 2007's bimanual experiment on the MJCF pair: the noise-free field runs, the
correction measures and the noisy trials, with the field and the arm's stiffness on the left
hand (the builder, the field and the spring: :mod:`.bimanual`).

Corrections (:func:`correction_measures`) are those of the Euclidean model
(:func:`mjofc.tasks.experiments.diedrichsen.correction_measures`, called on the MuJoCo hands'
true positions): over the movement (until the base run's forward speed of the left hand falls
below 10 % of its peak), against D0, the lateral displacement the field causes with neither
feedback nor stiffness — here the base run's commands replayed open loop with and without the
field, no spring — within = 1 - Σ d_P / Σ D0 and between = -Σ d_U / Σ D0 (positive reduces the
task error). Mean traces are noise-free closed-loop runs (no sensory noise); :func:`noisy_trials`
adds the paper's sensory noise.

A stiffness or field gain that makes the closed loop diverge (a non-finite state, or a hand more
than :data:`~mjofc.tasks.experiments.bimanual.WORKSPACE` from its start) raises ``ValueError``
naming the parameter, before anything is written.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ..sim.closed_loop import ClosedLoopResult
from .bimanual import (OTHER_SITE, PERTURBED_SITE, STIFFNESS, BimanualExperiment, Diverged, check_parameters,
                       plant_perturbations, run_pair)
from .diedrichsen import Corrections
from .diedrichsen import FieldResponse as EuclideanResponse
from .diedrichsen import correction_measures as euclidean_corrections

__all__ = ["FieldResponse", "field_response", "correction_measures", "noisy_trials"]


def _perturbed(exp: BimanualExperiment, policy, n_trials: int, rng, field_gain: float, stiffness: float, *,
               anchor: str, quiet: bool, meta: dict | None = None, trials=None,
               workspace: bool = True) -> ClosedLoopResult:
    """:func:`~mjofc.tasks.experiments.bimanual.run_pair` with the field and the spring; on
    divergence a ``ValueError`` that names the parameter responsible: the field gain when the
    field diverges without the spring too, else the stiffness."""
    try:
        return run_pair(exp, policy, n_trials, rng, plant_perturbations(exp, field_gain, stiffness, anchor=anchor,
                                                                        trials=trials),
                        quiet=quiet, meta=meta, workspace=workspace)
    except Diverged as err:
        where = str(err)
    culprit = "stiffness"
    if field_gain != 0:
        try:
            run_pair(exp, exp.policy, 1, np.random.default_rng(0), plant_perturbations(exp, field_gain, 0.0),
                     quiet=True)
        except Diverged:
            culprit = "field_gain"
    if culprit == "field_gain":
        raise ValueError(f"field_gain = {field_gain:g} N·s/m makes the closed loop diverge (it diverges without "
                         f"the spring too; stiffness {stiffness:g} N/m): {where}; use a smaller field gain") from None
    raise ValueError(f"stiffness = {stiffness:g} N/m makes the closed loop diverge (field gain {field_gain:g} "
                     f"N·s/m): {where}; use a smaller stiffness") from None


@dataclass(frozen=True, eq=False)
class FieldResponse:
    """Noise-free responses of the pair to a field on the left hand.

    time (N,) s; base, field, uncorrected: {site: (N, 3)} hand positions and ``*_vel`` the
    velocities (world frame): base = spring, no field (closed loop); field = spring and field
    (closed loop, the controller unaware of both); uncorrected = the base run's commands
    replayed open loop with the field and no spring, minus the same replay without the field,
    plus the base path (so that uncorrected - base is D0). qpos: {"base", "field"} (N, nq).
    """

    time: np.ndarray
    base: dict
    field: dict
    uncorrected: dict
    base_vel: dict
    field_vel: dict
    qpos: dict
    field_gain: float
    stiffness: float


def field_response(exp: BimanualExperiment, field_gain: float, stiffness: float = STIFFNESS, *,
                   anchor: str = "path") -> FieldResponse:
    """Run the base, field and open-loop replays without noise; see :class:`FieldResponse`.

    Raises ``ValueError`` naming the stiffness (base run) or the field gain (field run) when
    the closed loop diverges.
    """
    field_gain, stiffness = check_parameters(field_gain, stiffness)
    rng = np.random.default_rng(0)  # no noise is drawn; the closed loop wants a generator
    base = _perturbed(exp, exp.policy, 1, rng, 0.0, stiffness, anchor=anchor, quiet=True)
    field = _perturbed(exp, exp.policy, 1, rng, field_gain, stiffness, anchor=anchor, quiet=True)
    n, p, m = exp.lqg.n, exp.lqg.p, exp.lqg.m
    replay = SimpleNamespace(L=np.zeros((exp.N - 1, m, n)), K=np.zeros((exp.N - 1, n, p)), l=base.u[0])
    rep = _perturbed(exp, replay, 2, rng, field_gain, 0.0, anchor=anchor, quiet=True, trials=[0.0, 1.0],
                     workspace=False)
    sites = (PERTURBED_SITE, OTHER_SITE)
    unc = {s: base.hand[s][0] + rep.hand[s][1] - rep.hand[s][0] for s in sites}
    return FieldResponse(time=base.t, base={s: base.hand[s][0].copy() for s in sites},
                         field={s: field.hand[s][0].copy() for s in sites}, uncorrected=unc,
                         base_vel={s: base.hand_vel[s][0].copy() for s in sites},
                         field_vel={s: field.hand_vel[s][0].copy() for s in sites},
                         qpos={"base": base.qpos[0].copy(), "field": field.qpos[0].copy()},
                         field_gain=field_gain, stiffness=stiffness)


# layout of the Euclidean model's state that its correction_measures reads
_EUCLID_INDEX = {"L.p": [0, 1], "L.v": [2, 3], "R.p": [4, 5], "R.v": [6, 7]}


def correction_measures(resp: FieldResponse) -> Corrections:
    """Within- and between-hand correction of ``resp``: the Euclidean model's
    :func:`mjofc.tasks.experiments.diedrichsen.correction_measures`, applied to the MuJoCo hands' true
    x-y positions and velocities (left = perturbed "L", right = "R")."""
    L, R = PERTURBED_SITE, OTHER_SITE

    def layout(pos, vel):
        return np.column_stack([pos[L][:, :2], vel[L][:, :2], pos[R][:, :2], vel[R][:, :2]])

    zero = {s: np.zeros_like(v) for s, v in resp.base_vel.items()}
    euclid = EuclideanResponse(time=resp.time, base=layout(resp.base, resp.base_vel),
                               field=layout(resp.field, resp.field_vel),
                               uncorrected=layout(resp.uncorrected, zero), field_gain=resp.field_gain,
                               stiffness=resp.stiffness, hand="L")
    return euclidean_corrections(euclid, SimpleNamespace(index=_EUCLID_INDEX))


def noisy_trials(exp: BimanualExperiment, field_gain: float, stiffness: float, n_trials: int,
                 rng: np.random.Generator, *, anchor: str = "path", meta: dict | None = None) -> ClosedLoopResult:
    """``n_trials`` closed-loop trials with the paper's sensory noise (no motor noise), the
    field and the spring on the left hand. ``ValueError`` naming the parameter on divergence."""
    field_gain, stiffness = check_parameters(field_gain, stiffness)
    if not (isinstance(n_trials, (int, np.integer)) and not isinstance(n_trials, bool) and n_trials >= 1):
        raise ValueError(f"n_trials must be an integer >= 1; got {n_trials!r}")
    return _perturbed(exp, exp.policy, int(n_trials), rng, field_gain, stiffness, anchor=anchor, quiet=False,
                      meta=meta)
