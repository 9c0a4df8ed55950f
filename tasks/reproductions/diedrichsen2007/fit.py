"""Diedrichsen 2007, Suppl. "Sensitivity Analysis of Arm Stiffness": the least-squares fit of
the perturbed arm's stiffness to its lateral velocity (``diedrichsen2007-fit``, both plants).

The experiment's data are not available: "observed" data are simulated at the paper's fitted
129.9 N/m (two cursors, :data:`FIT_DIRECTION` field) with the paper's sensory noise, and the fit
(:func:`mjofc.tasks.experiments.stiffness_fit.fit_stiffness`) has to recover that stiffness.
Simulate → fit → plot (:mod:`.figures`) → the claim.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import simulate
from ....models.diedrichsen import field_gain_for, perturbed_plant
from ...experiments import bimanual as bm
from ...experiments import bimanual_runs as br
from ...experiments.diedrichsen import true_problem
from ...experiments.stiffness_fit import fit_stiffness
from .. import Claim, reproduction
from .euclidean import controller, system
from .figures import fit_figure
from .metrics import FIELD_GAIN, PERTURBED, STIFFNESS

__all__ = ["FIT_DIRECTION", "synthetic_observation", "fit"]

FIT_DIRECTION = "rightward"


def synthetic_observation(trials: int, rng: np.random.Generator, *, stiffness: float = STIFFNESS,
                          cursor: str = "two", direction: str = FIT_DIRECTION):
    """"Observed" data: the mean lateral velocity of the perturbed hand over ``trials`` noisy
    trials (the paper's sensory noise, no motor noise) at a known ``stiffness``; (time_s, v)."""
    plant, policy = system(), controller(cursor)
    gain = field_gain_for(direction, FIELD_GAIN)
    true = true_problem(policy.problem, perturbed_plant(plant, field_gain=gain, stiffness=stiffness))
    x = simulate(policy, trials, rng, plant=true).x
    return np.arange(policy.N) * plant.dt, x[:, :, plant.index[f"{PERTURBED}.v"][0]].mean(axis=0)


@reproduction("diedrichsen2007-fit", title="Stiffness fit to the perturbed hand's lateral velocity",
              source="Diedrichsen 2007, Suppl. 'Sensitivity Analysis of Arm Stiffness' (129.9 N/m)", trials=1000,
              plants=("linear", "mujoco"))
def fit(ctx):
    """Least-squares stiffness from two-cursor data
    (:func:`mjofc.tasks.experiments.stiffness_fit.fit_stiffness`).

    The experiment's data are not available; the "observed" trace is the mean of ``ctx.trials``
    simulated trials with sensory noise at k = 129.9 N/m (rightward field), and the fit has to
    recover that k. ``mjofc fit-stiffness DATA.csv`` runs the same fit on a measured trace.

    ``--plant mujoco``: the same search (``fit_stiffness(simulate=...)``) with the MuJoCo pair as
    the model of the trace, and "observed" data from noisy MuJoCo trials at 129.9 N/m
    (:func:`mjofc.tasks.experiments.bimanual_runs.noisy_trials`; the left hand's lateral
    velocity, averaged).
    """
    gain = field_gain_for(FIT_DIRECTION, FIELD_GAIN)
    if ctx.plant == "mujoco":
        exp = bm.build("two")
        observed = br.noisy_trials(exp, gain, STIFFNESS, ctx.trials, ctx.rng(0))
        t, v = observed.t, observed.hand_vel["left_hand"][:, :, 0].mean(axis=0)

        def model(k):
            resp = br.field_response(exp, gain, k)
            return resp.time, resp.field_vel["left_hand"][:, 0]

        res = fit_stiffness(t, v, field_gain=gain, cursor="two", simulate=model, grid_points=60)
    else:
        t, v = synthetic_observation(ctx.trials, ctx.rng(0))
        res = fit_stiffness(t, v, field_gain=gain, cursor="two", policy=controller("two"), plant=system())
    err = abs(res.stiffness - STIFFNESS) / STIFFNESS
    metrics = {"true_stiffness": STIFFNESS, "fitted_stiffness": res.stiffness, "relative_error": err,
               "rms_residual_m_s": res.rms_residual, "n_samples": res.n_samples}
    fit_figure(ctx, t, v, res)
    claims = [Claim("the fit recovers the stiffness the data were simulated with (within 5 %)",
                    err < 0.05 and not res.at_bound,
                    f"fitted {res.stiffness:.1f} N/m, true {STIFFNESS:g} N/m ({100 * err:.2f} %)")]
    return metrics, claims
