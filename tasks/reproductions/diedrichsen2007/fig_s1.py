"""Diedrichsen 2007, Suppl. Fig. S1: a lateral force field on the left hand, one cursor against
two (``diedrichsen2007-figS1``, both plants).

Parameters: a field F_x = ±b v_y, b = 5 N·s/m, leftward and rightward, on the left hand, and the
perturbed arm's stiffness (fitted in the paper: 129.9 N/m) as a lateral spring; the controller's
internal model has neither (step 5 of the supplement's simulation loop). Build and solve
(:mod:`.euclidean`, :mod:`.pair`) → simulate noise-free and with the paper's sensory noise →
measure the corrections → plot (:mod:`.figures`) → the claims of :func:`~.metrics.figS1_claims`.

The controller does not know the arm's spring, which is undamped: after the correction the
perturbed hand keeps oscillating laterally at sqrt(k/l)/2π ≈ 2.6 Hz (Fig. S1C), so the
correction measures use the movement period only.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import simulate
from ....models.diedrichsen import field_gain_for, perturbed_plant
from ...experiments.diedrichsen import true_problem
from .. import reproduction
from .euclidean import controller, corrections, movement_window, sd_max, system, traces
from .figures import comparison_figure, figS1_figure, figS1_mujoco_figure, figS1_mujoco_trials_figure
from .metrics import (CURSORS, DIRECTIONS, FIELD_GAIN, PERTURBED, PLANTS, STIFFNESS, figS1_claims, peak_velocity_ratio,
                      s1_metrics, trial_corrections)
from .pair import experiment, figS1_runs

__all__ = ["fig_s1", "euclidean_runs"]


def euclidean_runs(ctx) -> tuple[dict, dict]:
    """The Euclidean model's Fig. S1 metrics (:func:`~.metrics.s1_metrics`) and runs
    {(cursor, direction): (FieldResponse, trial s.d. (N, n))}: noise-free field responses and
    ``ctx.trials`` noisy trials per condition, the field and its no-field base with the same
    random numbers (one stream per cursor and direction); the corrections over the noisy
    trials with their standard errors (:func:`~.metrics.trial_corrections`)."""
    plant = system()
    ix = plant.index
    px, rp = ix[f"{PERTURBED}.p"][0], ix["R.p"]
    pvx, rvx = ix[f"{PERTURBED}.v"][0], ix["R.v"][0]
    per, peak, trial_sd, change, trial, vel_ratio, runs = {}, {}, {}, {}, {}, {}, {}
    for ci, cursor in enumerate(CURSORS):
        policy = controller(cursor)
        per_dir = corrections(cursor)["per_direction"]
        base_true = true_problem(policy.problem, perturbed_plant(plant, field_gain=0.0, stiffness=STIFFNESS))
        for j, d in enumerate(DIRECTIONS):
            gain = field_gain_for(d, FIELD_GAIN)
            resp = traces(cursor, d)
            true = true_problem(policy.problem, perturbed_plant(plant, field_gain=gain, stiffness=STIFFNESS))
            stream = 10 * ci + j  # the field and its no-field base draw the same random numbers
            field = simulate(policy, ctx.trials, ctx.rng(stream), plant=true).x
            base = simulate(policy, ctx.trials, ctx.rng(stream), plant=base_true).x
            sd = field.std(axis=0, ddof=1)
            runs[cursor, d] = (resp, sd)
            per[cursor, d] = per_dir[d]
            peak[cursor, d] = float(np.abs(resp.field[:, px] - resp.base[:, px]).max())
            trial_sd[cursor, d] = sd_max(sd, ix)
            change[cursor, d] = float(np.abs(field[:, :, rp] - base[:, :, rp]).max())
            w, d0, sign = movement_window(resp, per_dir[d])
            trial[cursor, d] = trial_corrections(sign, d0, field[:, w, px], field[:, w, rp[0]], base[:, w, px],
                                                 base[:, w, rp[0]])
            vel_ratio[cursor, d] = peak_velocity_ratio(sign, resp.field[w, pvx] - resp.base[w, pvx],
                                                       resp.field[w, rvx] - resp.base[w, rvx])
    return s1_metrics(per, peak, trial_sd, change, trial, vel_ratio), runs


@reproduction("diedrichsen2007-figS1", title="Force field on the left hand, one vs two cursors (Fig. S1)",
              source="Diedrichsen 2007, Suppl. 'Force-Field Simulations', Fig. S1", trials=200, plants=PLANTS)
def fig_s1(ctx):
    """Leftward and rightward field on the left hand; the controller assumes no field.

    Measures (:func:`mjofc.tasks.experiments.diedrichsen.correction_measures`), over the
    movement (until the forward speed falls below 10 % of its peak), against D0, the lateral
    displacement the field would cause with neither feedback nor stiffness:

    * within = 1 - Σ d_P / Σ D0: the fraction of the uncorrected perturbation the perturbed hand
      removes (feedback and stiffness); positive reduces the error.
    * between = -Σ d_U / Σ D0: the unperturbed hand's displacement against the field; positive
      is the direction that reduces the one-cursor error (0: no response).

    d_P, d_U: lateral displacement of the perturbed / unperturbed hand, signed along the field.
    Both are displacement shares of the uncorrected perturbation; ``between_peak_ratio`` and
    ``between_peak_velocity_ratio`` give the unperturbed hand's response size against the
    perturbed hand's instead (peak displacement, peak lateral-velocity change; see
    :mod:`.metrics`). Metrics without a direction are means over the two field directions;
    ``ctx.trials`` noisy trials (sensory noise, no motor noise) per condition give the trial
    s.d., ``trial_*_correction`` and their standard errors ``trial_*_correction_se`` (field
    against no-field trials, :func:`~.metrics.trial_corrections`: the claims' statistics) and,
    the no-field trials having the same random numbers, the field's effect on the unperturbed
    hand (:func:`~.metrics.s1_metrics`).

    ``--plant mujoco``: the same on the MuJoCo pair (noise-free closed loops of
    :func:`mjofc.tasks.experiments.bimanual_runs.field_response`,
    :func:`mjofc.tasks.experiments.bimanual_runs.noisy_trials`; :func:`~.pair.figS1_runs`);
    figures ``figS1_mujoco.png``, ``figS1_mujoco_trials.png`` and ``euclidean_vs_mujoco.png``
    (the Euclidean model's and the pair's traces side by side).
    """
    if ctx.plant == "mujoco":
        metrics, runs, noisy = figS1_runs(ctx)
        exps = {c: experiment(c) for c in CURSORS}
        figS1_mujoco_figure(ctx, exps, runs, metrics)
        figS1_mujoco_trials_figure(ctx, noisy)
        comparison_figure(ctx, exps, runs, metrics)
    else:
        metrics, runs = euclidean_runs(ctx)
        figS1_figure(ctx, runs, metrics)
    return metrics, figS1_claims(metrics)
