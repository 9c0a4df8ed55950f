"""The Euclidean model (Suppl. S1–S10) built and solved once per cursor condition, and its
noise-free field responses and corrections, for the reproductions on ``--plant linear`` and for
the comparisons on ``--plant mujoco``.

Model: :mod:`mjofc.models.diedrichsen` (the plant, S1–S6) and
:mod:`mjofc.tasks.experiments.diedrichsen` (costs S7–S9, the solution S10, the noise-free loop and
the correction measures), whose docstrings give the state layout and every reading.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ....models import diedrichsen as dm
from ...experiments import diedrichsen as de
from .metrics import CURSORS, DIRECTIONS, FIELD_GAIN, PERTURBED, STIFFNESS, step_gain_metrics

__all__ = ["system", "controller", "corrections", "sweep_point", "traces", "gains_metrics", "gain_block_norms",
           "sd_max", "movement_window"]


@lru_cache(maxsize=None)
def system():
    """The internal model, :func:`mjofc.models.diedrichsen.bimanual_system` at its defaults (cached)."""
    return dm.bimanual_system()


@lru_cache(maxsize=None)
def controller(cursor: str):
    """The optimal policy (S10 + Kalman) for ``cursor`` on the internal model (cached)."""
    return de.solve(de.bimanual_problem(cursor, plant=system()))


def traces(cursor: str, direction: str, stiffness: float = STIFFNESS, b: float = FIELD_GAIN) -> de.FieldResponse:
    """The noise-free field response of :func:`controller` for one field direction."""
    return de.field_response(controller(cursor), system(), field_gain=dm.field_gain_for(direction, b),
                             stiffness=stiffness, hand=PERTURBED)


def corrections(cursor: str, stiffness: float = STIFFNESS, b: float = FIELD_GAIN) -> dict:
    """Within/between correction for both field directions and their means (module-level: picklable)."""
    plant = system()
    per = {d: de.correction_measures(traces(cursor, d, stiffness, b), plant) for d in DIRECTIONS}
    return {"within": float(np.mean([c.within for c in per.values()])),
            "between": float(np.mean([c.between for c in per.values()])),
            "peak_ratio": float(np.mean([c.peak_ratio for c in per.values()])), "per_direction": per}


def sweep_point(args) -> dict:
    """{"within", "between", "peak_ratio"} at (cursor, stiffness): one point of Fig. S3's sweep
    (module-level: picklable)."""
    cursor, k = args
    c = corrections(cursor, k)
    return {key: c[key] for key in ("within", "between", "peak_ratio")}


def gains_metrics() -> dict:
    """offdiag_gain_ratio_{one,two}_cursor of the Euclidean controllers and the one-cursor gains'
    per-step measures (:func:`~.metrics.step_gain_metrics`)."""
    plant = system()
    m = {f"offdiag_gain_ratio_{c}_cursor": de.offdiag_gain_ratio(controller(c).L, plant) for c in CURSORS}
    return {**m, **step_gain_metrics(*gain_block_norms(controller("one").L))}


def gain_block_norms(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(within (N-1,), between (N-1,)): Frobenius norms of the Euclidean gains L[t]'s within-hand
    blocks (each hand's commands on its own states) and between-hand blocks (on the other's)."""
    ix = system().index
    within = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix[h]] ** 2, axis=(1, 2)) for h in dm.HANDS))
    between = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix["R" if h == "L" else "L"]] ** 2, axis=(1, 2))
                          for h in dm.HANDS))
    return within, between


def movement_window(resp: de.FieldResponse, c: de.Corrections) -> tuple[slice, float, float]:
    """(window, Σ D0, sign) of a noise-free response and its correction measures: the movement
    window of :func:`mjofc.tasks.experiments.diedrichsen.correction_measures` (time points up to
    ``c.window_s``), the uncorrected perturbation summed over it (m, signed along the field) and
    the field's sign."""
    sign = float(np.sign(resp.field_gain))
    w = slice(0, int(np.searchsorted(resp.time, c.window_s + 1e-9)))
    px = system().index[f"{PERTURBED}.p"][0]
    return w, float(sign * (resp.uncorrected[w, px] - resp.base[w, px]).sum()), sign


def sd_max(sd: np.ndarray, ix: dict) -> float:
    """The largest across-trial s.d. of the perturbed hand's lateral velocity (m/s)."""
    return float(sd[:, ix[f"{PERTURBED}.v"][0]].max())
