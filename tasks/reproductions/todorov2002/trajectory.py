"""Todorov & Jordan 2002, Sims 3–6 (Figs. 3, 4): the pieces the trajectory simulations share.

The plant (Suppl. §2–3, parameters in :mod:`.params`): a 1-kg 2-D point mass with second-order
muscles, the circular motor noise of Suppl. §2, 4 steps of extra sensory delay, R = r/N·I.
Targets are numbers times a constant-1 state (the tracking form of Suppl. §2; with known
targets it is the same cost as target states).

Time: the paper's time index t = 1..T is in units of 10 ms (Suppl. §1), so the 0-based index
k of a state is at (k + 1)·10 ms and a movement of D ms has N = D/10 time points (Sim 1: 50
points for 500 ms); :func:`step_of` and :func:`ms_of` convert.

Positional variance along the path (Methods): :func:`mjofc.tasks.analysis.trajectory.path_variance`
(100 points, nearest point on each trial's resampled path, 5 % trimmed at each end), in cm².
"At the targets": at the mean-path point nearest each intermediate target; "between the
targets": at the arc-length midpoints between consecutive intermediate targets (the paper's
"midpoints between those targets"). Conditions that are compared run on common random
numbers: the same seed and the same state, sensor and control sizes give the same noise draws.
A difference of along-path variances is claimed when it exceeds 3 standard errors over trials
(:func:`variance_contrast`, :mod:`.criteria`).
"""

from __future__ import annotations

import numpy as np

from ....controllers.costs import CostBuilder, position_error, stop_error
from ....controllers.delay import augment_delay
from ....controllers.linear_sim import simulate
from ....controllers.lqg import make_problem, solve_finite_horizon
from ....models.linear import tj_point_masses
from ...analysis.trajectory import path_variance
from .criteria import se_of_mean
from .params import DELAY_STEPS, DT, EFFORT_R, MUSCLE_TAU, SIGMA_S, SIGMA_U


def step_of(ms: float) -> int:
    """0-based time index of the paper's time ``ms`` (index k is at (k + 1)·10 ms)."""
    return int(round(ms / (DT * 1000))) - 1


def ms_of(k):
    """The paper's time (ms) of 0-based time index(es) ``k``."""
    return (np.asarray(k) + 1) * round(DT * 1000)


# --- build ---------------------------------------------------------------------------------
def point_mass():
    """The 2-D point mass of Suppl. §2 with one constant-1 state (``index["extra"][0]``)."""
    return tj_point_masses(2, tau=MUSCLE_TAU, sigma_u=SIGMA_U, sigma_s=SIGMA_S,
                           motor_noise="circular", dt=DT, n_extra=1)


def point_mass_problem(plant, Q, start, *, start_sd=0.0):
    """The LQG problem of cost ``Q`` (N, n, n) from ``start`` (m): initial state (start position,
    constant 1, s.d. ``start_sd`` on the positions), effort R = r/N·I, and the 4-step extra
    sensory delay."""
    n, P, c = plant.n, plant.index["pos"], plant.index["extra"][0]
    x1 = np.zeros(n)
    x1[P], x1[c] = start, 1.0
    S1 = np.zeros((n, n))
    S1[P, P] = start_sd ** 2
    N = Q.shape[0]
    problem = make_problem(plant.A, plant.B, plant.H, Q, EFFORT_R / N * np.eye(2), x1, S1,
                           C=plant.C, sensor_cov=plant.sensor_cov)
    return augment_delay(problem, DELAY_STEPS)


def via_point_task(start, targets, steps, N, *, error_scale=None):
    """The via-point problem of Suppl. §2: pass ``targets[j]`` (m) at time index ``steps[j]``,
    the last one at N-1 where the movement also stops. ``error_scale[j]`` multiplies target j's
    error rows (Sim 4). Returns (problem, plant)."""
    plant = point_mass()
    targets = np.atleast_2d(np.asarray(targets, float))
    steps = [int(s) for s in steps]
    if len(steps) != len(targets) or steps[-1] != N - 1:
        raise ValueError("need one passage step per target, the last one at N - 1")
    n, P, c = plant.n, plant.index["pos"], plant.index["extra"][0]
    scale = np.ones(len(targets)) if error_scale is None else np.asarray(error_scale, float)
    w = 1.0 / (len(targets) + 2)  # P positional constraints + velocity + force
    cb = CostBuilder(n, N)
    for k, g, s in zip(steps, targets, scale):
        cb.add(k, s * position_error(n, P, const=c, value=g), w)
    cb.add(-1, stop_error(n, plant.index["vel"], plant.index["force"]), w)
    return point_mass_problem(plant, cb.Q, start), plant


# --- solve ---------------------------------------------------------------------------------
def solve(problem, rtol=1e-12):
    """The optimal policy of ``problem``."""
    return solve_finite_horizon(problem.A, problem.B, problem.H, problem.Q, problem.R,
                                problem.x1, problem.S1, C=problem.C,
                                sensor_cov=problem.sensor_cov, rtol=rtol, max_iter=5000)


# --- measure -------------------------------------------------------------------------------
def target_variances(pv, via_cm):
    """Along-path variance at the via points (cm, (J, 2)) and at the arc-length midpoints
    between consecutive via points: (at (J,), between (J-1,), at indices, midpoint indices)."""
    at_idx = [pv.at(p) for p in via_cm]
    mid_idx = [pv.at_fraction((pv.s[a] + pv.s[b]) / 2) for a, b in zip(at_idx[:-1], at_idx[1:])]
    return pv.var[at_idx], pv.var[mid_idx], at_idx, mid_idx


def mean_weights(pv, idx) -> np.ndarray:
    """Weights (n_points,) that average the along-path variance over the points ``idx``."""
    w = np.zeros(len(pv.var))
    np.add.at(w, np.asarray(idx, int), 1.0 / len(idx))
    return w


def modulation_weights(pv, middle: float = 0.6) -> np.ndarray:
    """Gradient (n_points,) of :func:`~mjofc.tasks.analysis.trajectory.modulation_index` with
    respect to the variance, the points of the maximum and minimum held fixed (delta method)."""
    lo = (1 - middle) / 2
    sel = np.flatnonzero((pv.s >= lo) & (pv.s <= 1 - lo))
    v = pv.var[sel]
    m, mi = v.mean(), (v.max() - v.min()) / v.mean()
    w = np.zeros(len(pv.var))
    w[sel] = -mi / (m * len(sel))
    w[sel[np.argmax(v)]] += 1.0 / m
    w[sel[np.argmin(v)]] -= 1.0 / m
    return w


def variance_contrast(terms) -> tuple[float, float]:
    """Σ_j w_j · var_j over ``terms`` [(PathVariance, weights (n_points,)), ...] on the same
    trials, and its standard error over trials (:mod:`.criteria`): trial k contributes
    n/(n−1)·Σ_j w_j · dev2_j[k], paired across the terms (conditions on common random numbers
    share trial k's noise draws)."""
    n = terms[0][0].dev2.shape[0]
    value = sum(float(w @ pv.var) for pv, w in terms)
    c = sum(pv.dev2 @ w for pv, w in terms) * n / (n - 1)
    return value, se_of_mean(c)


def run_condition(problem, plant, trials, rng, via_m):
    """Solve, simulate ``trials`` and measure the variance along the path at the via points."""
    policy = solve(problem)
    tr = simulate(policy, trials, rng)
    pos_cm = tr.x[:, :, plant.index["pos"]] * 100
    pv = path_variance(pos_cm)
    at, between, ai, mi = target_variances(pv, np.asarray(via_m) * 100)
    return dict(policy=policy, pos_cm=pos_cm, pv=pv, at=at, between=between, at_idx=ai, mid_idx=mi)
