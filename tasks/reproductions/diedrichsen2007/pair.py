"""The MuJoCo pair's runs for ``diedrichsen2007-gains``, ``-figS1`` and ``-figS3`` on
``--plant mujoco`` and for ``diedrichsen2007-mujoco``, in the metrics the Euclidean model's runs
give (:mod:`.metrics`).

The supplement's experiment (S1–S10) on ``bimanual_pair`` — two planar two-link arms,
linearized with ``mjd_transitionFD`` at the start posture and then along the mean path (a
time-varying A[t]) into the supplement's cost and sensor structure, simulated in closed loop on
the nonlinear plant. Every modelling choice (senses, noise, effort, targets, the field and the
arm's stiffness as a lateral spring toward the hand's planned path, both on the left hand
through ``xfrc_applied`` and unknown to the controller) is in
:mod:`mjofc.tasks.experiments.bimanual`; the field runs in
:mod:`mjofc.tasks.experiments.bimanual_runs`. The correction measures are the Euclidean model's
(:func:`mjofc.tasks.experiments.diedrichsen.correction_measures`) on the MuJoCo hands' true
positions.

Mean traces are noise-free runs; the noisy trials carry the paper's sensory noise (no motor
noise), each field condition run with the same random numbers as its no-field base, so that a
hand that does not respond to the field has exactly the base's trials.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ....models.diedrichsen import field_gain_for
from ...experiments import bimanual as bm
from ...experiments import bimanual_runs as br
from .metrics import (CURSORS, DIRECTIONS, FIELD_GAIN, STIFFNESS, peak_velocity_ratio, s1_metrics, step_gain_metrics,
                      trial_corrections)

__all__ = ["L_SITE", "R_SITE", "experiment", "mujoco_corrections", "sweep_point", "gains_metrics", "movement_window",
           "figS1_runs"]

L_SITE, R_SITE = bm.PERTURBED_SITE, bm.OTHER_SITE


@lru_cache(maxsize=None)
def experiment(cursor: str) -> bm.BimanualExperiment:
    """The built and solved MuJoCo experiment for ``cursor`` (cached)."""
    return bm.build(cursor)


def mujoco_corrections(cursor: str, stiffness: float = STIFFNESS, b: float = FIELD_GAIN) -> dict:
    """Noise-free field responses on the pair for both directions, their correction measures
    and the means over the directions: {"within", "between", "peak_ratio", "per_direction":
    {d: Corrections}, "responses": {d: br.FieldResponse}}. ``ValueError`` naming the stiffness
    (or the field gain) when the closed loop diverges."""
    exp = experiment(cursor)
    resp = {d: br.field_response(exp, field_gain_for(d, b), stiffness) for d in DIRECTIONS}
    per = {d: br.correction_measures(r) for d, r in resp.items()}
    return {"within": float(np.mean([c.within for c in per.values()])),
            "between": float(np.mean([c.between for c in per.values()])),
            "peak_ratio": float(np.mean([c.peak_ratio for c in per.values()])),
            "per_direction": per, "responses": resp}


def sweep_point(args) -> dict:
    """{"within", "between", "peak_ratio"} on the pair at (cursor, stiffness): one point of
    Fig. S3's sweep (module-level: picklable)."""
    cursor, k = args
    c = mujoco_corrections(cursor, k)
    return {key: c[key] for key in ("within", "between", "peak_ratio")}


def gains_metrics() -> dict:
    """offdiag_gain_ratio_{one,two}_cursor of the pair (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`)
    and the one-cursor gains' per-step measures (:func:`~.metrics.step_gain_metrics` on
    :func:`mjofc.tasks.experiments.bimanual.gain_norms`)."""
    m = {f"offdiag_gain_ratio_{c}_cursor": bm.offdiag_gain_ratio(experiment(c)) for c in CURSORS}
    return {**m, **step_gain_metrics(*bm.gain_norms(experiment("one")))}


def movement_window(resp: br.FieldResponse, c) -> tuple[slice, float, float]:
    """(window, Σ D0, sign) of a noise-free response on the pair and its correction measures
    ``c``: as :func:`~.euclidean.movement_window`, on the left hand's x position."""
    sign = float(np.sign(resp.field_gain))
    w = slice(0, int(np.searchsorted(resp.time, c.window_s + 1e-9)))
    return w, float(sign * (resp.uncorrected[L_SITE][w, 0] - resp.base[L_SITE][w, 0]).sum()), sign


def figS1_runs(ctx) -> tuple[dict, dict, dict]:
    """Fig. S1 on the pair: (metrics, runs, noisy). metrics: those of
    :func:`~mjofc.tasks.reproductions.diedrichsen2007.metrics.s1_metrics` from noise-free field
    responses and ``ctx.trials`` noisy trials per condition (the field and its no-field base with
    the same random numbers, one stream per cursor and direction, as on the Euclidean model);
    runs: {cursor: :func:`mujoco_corrections`}; noisy: {(cursor, direction): the field's noisy
    trials}. The corrections over the noisy trials (:func:`~.metrics.trial_corrections`) use the
    hands' true x positions, as the noise-free measures do."""
    exps = {c: experiment(c) for c in CURSORS}
    runs = {c: mujoco_corrections(c) for c in CURSORS}
    per, peak, trial_sd, change, trial, vel_ratio, noisy = {}, {}, {}, {}, {}, {}, {}
    for ci, c in enumerate(CURSORS):
        for j, d in enumerate(DIRECTIONS):
            r = runs[c]["responses"][d]
            per[c, d] = runs[c]["per_direction"][d]
            peak[c, d] = float(np.abs(r.field[L_SITE][:, 0] - r.base[L_SITE][:, 0]).max())
            stream = 10 * ci + j
            base = br.noisy_trials(exps[c], 0.0, STIFFNESS, ctx.trials, ctx.rng(stream))
            res = br.noisy_trials(exps[c], field_gain_for(d, FIELD_GAIN), STIFFNESS, ctx.trials, ctx.rng(stream))
            noisy[c, d] = res
            trial_sd[c, d] = float(res.hand_vel[L_SITE][:, :, 0].std(axis=0, ddof=1).max())
            change[c, d] = float(np.abs(res.hand[R_SITE][:, :, :2] - base.hand[R_SITE][:, :, :2]).max())
            w, d0, sign = movement_window(r, per[c, d])
            trial[c, d] = trial_corrections(sign, d0, res.hand[L_SITE][:, w, 0], res.hand[R_SITE][:, w, 0],
                                            base.hand[L_SITE][:, w, 0], base.hand[R_SITE][:, w, 0])
            vel_ratio[c, d] = peak_velocity_ratio(sign, r.field_vel[L_SITE][w, 0] - r.base_vel[L_SITE][w, 0],
                                                  r.field_vel[R_SITE][w, 0] - r.base_vel[R_SITE][w, 0])
    return s1_metrics(per, peak, trial_sd, change, trial, vel_ratio), runs, noisy
