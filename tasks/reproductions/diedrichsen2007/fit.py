"""Diedrichsen 2007, Suppl. "Sensitivity Analysis of Arm Stiffness": the least-squares fit of
the perturbed arm's stiffness to its lateral velocity (``diedrichsen2007-fit``, both plants).

The paper fits the stiffness (129.9 N/m) to the measured two-cursor data of its experiment 1;
those data are not available, so the paper's fit cannot be repeated. What runs here is a check
of the fitting procedure: "observed" data simulated by the same model at the paper's 129.9 N/m
(two cursors, :data:`FIT_DIRECTION` field, the paper's sensory noise), from which the fit
(:func:`mjofc.tasks.experiments.stiffness_fit.fit_stiffness`) has to recover that stiffness
within the sampling error of the simulated data (:func:`fit_standard_error`). Simulate → fit →
plot (:mod:`.figures`) → the check.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import simulate
from ....models.diedrichsen import field_gain_for, perturbed_plant
from ...experiments import bimanual as bm
from ...experiments import bimanual_runs as br
from ...experiments.diedrichsen import mean_path, true_problem
from ...experiments.stiffness_fit import fit_stiffness
from .. import check, reproduction
from .euclidean import controller, system
from .figures import fit_figure
from .metrics import FIELD_GAIN, N_SE, PERTURBED, STIFFNESS

__all__ = ["FIT_DIRECTION", "synthetic_trials", "synthetic_observation", "fit_standard_error", "fit"]

FIT_DIRECTION = "rightward"


def synthetic_trials(trials: int, rng: np.random.Generator, *, stiffness: float = STIFFNESS,
                     cursor: str = "two", direction: str = FIT_DIRECTION):
    """Simulated data: the lateral velocity of the perturbed hand in ``trials`` noisy trials (the
    paper's sensory noise, no motor noise) at a known ``stiffness``; (time_s (N,), v (trials, N))."""
    plant, policy = system(), controller(cursor)
    gain = field_gain_for(direction, FIELD_GAIN)
    true = true_problem(policy.problem, perturbed_plant(plant, field_gain=gain, stiffness=stiffness))
    x = simulate(policy, trials, rng, plant=true).x
    return np.arange(policy.N) * plant.dt, x[:, :, plant.index[f"{PERTURBED}.v"][0]]


def synthetic_observation(trials: int, rng: np.random.Generator, **kwargs):
    """"Observed" data: the mean over the trials of :func:`synthetic_trials`; (time_s, v) (N,) each."""
    t, v = synthetic_trials(trials, rng, **kwargs)
    return t, v.mean(axis=0)


def fit_standard_error(t: np.ndarray, trials: np.ndarray, model, k: float) -> float:
    """The standard error (N/m) of a stiffness fitted to the mean of ``trials`` (n, len(t)) by
    least squares with ``model(k) -> (model_time_s, v)``: the delta method at the fitted ``k``,
    se² = Jᵀ C J / (JᵀJ)², J = ∂v/∂k at the data's times (central difference, ±0.1 %) and C the
    covariance of the mean trace estimated from the trials (sample covariance / n, so the
    correlation of the residuals over time is kept)."""
    h = 1e-3 * max(k, 1.0)
    J = (np.interp(t, *model(k + h)) - np.interp(t, *model(max(k - h, 0.0)))) / (k + h - max(k - h, 0.0))
    C = np.cov(trials, rowvar=False) / trials.shape[0]
    return float(np.sqrt(J @ C @ J) / (J @ J))


@reproduction("diedrichsen2007-fit", title="Stiffness fit to the perturbed hand's lateral velocity",
              source="Diedrichsen 2007, Suppl. 'Sensitivity Analysis of Arm Stiffness' (129.9 N/m)", trials=1000,
              plants=("linear", "mujoco"))
def fit(ctx):
    """Least-squares stiffness from two-cursor data
    (:func:`mjofc.tasks.experiments.stiffness_fit.fit_stiffness`): a check of the procedure.

    The experiment's data are not available; the "observed" trace is the mean of ``ctx.trials``
    simulated trials with sensory noise at k = 129.9 N/m (rightward field), and the fit has to
    recover that k within 3 standard errors of the simulated data's sampling error
    (:func:`fit_standard_error`; ``fitted_stiffness_se``, ``fit_error_se`` the error in units of
    it). ``mjofc fit-stiffness DATA.csv`` runs the same fit on a measured trace.

    ``--plant mujoco``: the same search (``fit_stiffness(simulate=...)``) with the MuJoCo pair as
    the model of the trace, and "observed" data from noisy MuJoCo trials at 129.9 N/m
    (:func:`mjofc.tasks.experiments.bimanual_runs.noisy_trials`; the left hand's lateral
    velocity, averaged).
    """
    gain = field_gain_for(FIT_DIRECTION, FIELD_GAIN)
    if ctx.plant == "mujoco":
        exp = bm.build("two")
        observed = br.noisy_trials(exp, gain, STIFFNESS, ctx.trials, ctx.rng(0))
        t, trials = observed.t, observed.hand_vel["left_hand"][:, :, 0]

        def model(k):
            resp = br.field_response(exp, gain, k)
            return resp.time, resp.field_vel["left_hand"][:, 0]

        res = fit_stiffness(t, trials.mean(axis=0), field_gain=gain, cursor="two", simulate=model, grid_points=60)
    else:
        t, trials = synthetic_trials(ctx.trials, ctx.rng(0))
        plant, policy = system(), controller("two")
        vx = plant.index[f"{PERTURBED}.v"][0]

        def model(k):
            x, _ = mean_path(policy, perturbed_plant(plant, field_gain=gain, stiffness=k).A)
            return np.arange(policy.N) * plant.dt, x[:, vx]

        res = fit_stiffness(t, trials.mean(axis=0), field_gain=gain, cursor="two", policy=policy, plant=plant)
    v = trials.mean(axis=0)
    err = abs(res.stiffness - STIFFNESS) / STIFFNESS
    se = fit_standard_error(t, trials, model, res.stiffness)
    z = (res.stiffness - STIFFNESS) / se
    metrics = {"true_stiffness": STIFFNESS, "fitted_stiffness": res.stiffness, "relative_error": err,
               "rms_residual_m_s": res.rms_residual, "n_samples": res.n_samples,
               "fitted_stiffness_se": se, "fit_error_se": z}
    fit_figure(ctx, t, v, res)
    claims = [check(f"the fit recovers the stiffness the data were simulated with (within {N_SE:g} standard errors)",
                    abs(z) < N_SE and not res.at_bound,
                    f"fitted {res.stiffness:.1f} ± {se:.1f} N/m (s.e. from the {ctx.trials} simulated trials), true "
                    f"{STIFFNESS:g} N/m: {z:+.2f} s.e. ({100 * err:.2f} %). A check of the procedure on data "
                    "simulated by the same model: the paper's fit to its measured data cannot be repeated "
                    "without those data")]
    return metrics, claims
