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
from .metrics import CURSORS, DIRECTIONS, FIELD_GAIN, PERTURBED, STIFFNESS

__all__ = ["system", "controller", "corrections", "sweep_point", "traces", "gains_metrics", "gain_block_norms",
           "sd_max"]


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
    """offdiag_gain_ratio_{one,two}_cursor of the Euclidean controllers."""
    plant = system()
    return {f"offdiag_gain_ratio_{c}_cursor": de.offdiag_gain_ratio(controller(c).L, plant) for c in CURSORS}


def gain_block_norms(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(within (N-1,), between (N-1,)): Frobenius norms of the Euclidean gains L[t]'s within-hand
    blocks (each hand's commands on its own states) and between-hand blocks (on the other's)."""
    ix = system().index
    within = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix[h]] ** 2, axis=(1, 2)) for h in dm.HANDS))
    between = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix["R" if h == "L" else "L"]] ** 2, axis=(1, 2))
                          for h in dm.HANDS))
    return within, between


def sd_max(sd: np.ndarray, ix: dict) -> float:
    """The largest across-trial s.d. of the perturbed hand's lateral velocity (m/s)."""
    return float(sd[:, ix[f"{PERTURBED}.v"][0]].max())
