"""Diedrichsen 2007's stiffness fit (Suppl., "Sensitivity Analysis of Arm Stiffness"): the
stiffness of the perturbed arm by least squares on its lateral velocity in a force field.

The model of the trace is the Euclidean plant's noise-free loop
(:func:`mjofc.tasks.experiments.diedrichsen.mean_path` on
:func:`mjofc.models.diedrichsen.perturbed_plant`) or any other simulator given as
``simulate`` (e.g. the MuJoCo pair, :func:`mjofc.tasks.experiments.bimanual_runs.field_response`).
``mjofc fit-stiffness DATA.csv`` (:mod:`mjofc.scripts.fit_stiffness`) runs it on measured data.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...controllers.lqg import LinearPolicy
from ...models.diedrichsen import bimanual_system, perturbed_plant
from ...models.linear import LinearPlant
from .diedrichsen import MT, bimanual_problem, check_closed_loop, mean_path, solve

__all__ = ["MIN_FIT_SAMPLES", "FitResult", "check_velocity_data", "fit_stiffness"]

MIN_FIT_SAMPLES = 10


@dataclass(frozen=True, eq=False)
class FitResult:
    """Least-squares stiffness of the perturbed arm (:func:`fit_stiffness`).

    stiffness (N/m); rms_residual (m/s); r_squared: the fraction of the data's variance (about
    its mean) the fitted trace explains, 1 - SSE/SST (low: the model does not describe these
    data, whatever the stiffness); n_samples; time_s, observed, simulated (n_samples,):
    the data and the fitted model at the data's times; grid (N/m) and grid_sse ((m/s)²): the
    sum of squared residuals on the search grid; at_bound: the optimum lies on an end of the
    bounds (widen them); settings: field gain, cursor, bounds, hand.
    """

    stiffness: float
    rms_residual: float
    r_squared: float
    n_samples: int
    time_s: np.ndarray
    observed: np.ndarray
    simulated: np.ndarray
    grid: np.ndarray
    grid_sse: np.ndarray
    at_bound: bool
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready numbers (for :func:`mjofc.tasks.outputs.results.write_json`)."""
        return {"stiffness_n_per_m": self.stiffness, "rms_residual_m_s": self.rms_residual,
                "r_squared": self.r_squared, "n_samples": self.n_samples, "at_bound": self.at_bound, **self.settings,
                "time_s": self.time_s, "observed_m_s": self.observed, "simulated_m_s": self.simulated}


def check_velocity_data(time_s, lateral_velocity, *, horizon: float = MT,
                        names: tuple = ("time_s", "lateral_velocity")) -> tuple[np.ndarray, np.ndarray]:
    """Validate a velocity trace for :func:`fit_stiffness`; return float arrays (n,), (n,).

    ``ValueError`` naming the problem (and the column, from ``names``): different lengths,
    NaN or inf, fewer than :data:`MIN_FIT_SAMPLES` samples, time not strictly increasing, or
    times outside the simulated movement [0, horizon] s.
    """
    t = np.atleast_1d(np.asarray(time_s, dtype=float)).reshape(-1)
    v = np.atleast_1d(np.asarray(lateral_velocity, dtype=float)).reshape(-1)
    if t.shape != v.shape:
        raise ValueError(f"{names[0]} and {names[1]} must have the same length; got {t.size} and {v.size}")
    for name, a in zip(names, (t, v)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise ValueError(f"{name} has {bad.size} NaN/inf or missing value(s), the first at "
                             f"sample {int(bad[0])}; remove or fill them before the fit")
    if t.size < MIN_FIT_SAMPLES:
        raise ValueError(f"too few samples for the stiffness fit: {t.size}; need at least {MIN_FIT_SAMPLES}")
    step = np.diff(t)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise ValueError(f"{names[0]} must increase strictly: sample {i + 1} ({t[i + 1]:g} s) does not "
                         f"follow sample {i} ({t[i]:g} s)")
    if t[0] < -1e-9 or t[-1] > horizon + 1e-9:
        raise ValueError(f"{names[0]} must lie within the simulated movement, 0 to {horizon:g} s from "
                         f"movement start; got {t[0]:g} to {t[-1]:g} s")
    return t, v


def fit_stiffness(time_s, lateral_velocity, *, field_gain: float, cursor: str = "two",
                  bounds: tuple = (0.0, 5000.0), hand: str = "L", policy: LinearPolicy | None = None,
                  plant: LinearPlant | None = None, grid_points: int = 120, simulate=None) -> FitResult:
    """Stiffness k of the perturbed arm by least squares (Suppl., "Sensitivity Analysis").

    Minimizes Σ_i (v_obs(t_i) - v_sim(t_i; k))², the observed against the simulated lateral (x)
    velocity of the perturbed ``hand``: the noise-free model with the field F_x = ``field_gain``
    v_y and stiffness k, the controller unaware of both (two-cursor task by default, as in the
    paper). ``time_s``: s from movement start, strictly increasing, within [0, MT];
    ``lateral_velocity``: m/s, positive rightward (see :func:`check_velocity_data`). The model
    is interpolated linearly to the data's times. Search: the sum of squares on ``grid_points``
    log-spaced stiffnesses over ``bounds`` (and the lower bound), then a bounded scalar
    minimization between the grid neighbours of the best point. ``policy``/``plant``: the
    controller and its internal model (default: :func:`bimanual_problem` for ``cursor``, solved).
    ``simulate``: another model of the trace, ``simulate(k) -> (model_time_s, lateral_velocity)``
    (e.g. the MuJoCo pair, :mod:`mjofc.tasks.experiments.bimanual_runs`); it replaces the
    Euclidean plant and must raise ``ValueError`` when its closed loop diverges.

    The sum of squares has local minima (the spring's oscillation frequency moves with k), so
    the grid is dense (``grid_points`` = 120 over 1–5000 N/m: neighbours 7 % apart) and the
    local search only refines the grid's best point.

    Raises ``ValueError`` for bad data, bounds or field gain, and when the closed loop diverges
    at the upper bound.
    """
    from scipy.optimize import minimize_scalar

    if not (isinstance(grid_points, (int, np.integer)) and grid_points >= 2):
        raise ValueError(f"grid_points must be an integer >= 2; got {grid_points!r}")
    lo, hi = (float(b) for b in bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise ValueError(f"bounds must be two finite stiffnesses 0 <= low < high (N/m); got {bounds!r}")
    if not (np.isfinite(field_gain) and field_gain != 0):
        raise ValueError(f"field_gain must be a finite, non-zero number (N·s/m); got {field_gain!r}")
    if simulate is None:
        plant = bimanual_system() if plant is None else plant
        policy = solve(bimanual_problem(cursor, plant=plant)) if policy is None else policy
        model_t = np.arange(policy.N) * plant.dt
        vx = plant.index[f"{hand}.v"][0]

        def run(k):
            x, _ = mean_path(policy, perturbed_plant(plant, field_gain=field_gain, stiffness=k, hand=hand).A)
            return x

        check_closed_loop(run(hi), plant, what=f"stiffness {hi:g} N/m (the fit's upper bound) and field "
                          f"gain {field_gain:g} N·s/m")

        def simulate(k):
            return model_t, run(k)[:, vx]
    model_t, top = simulate(hi)  # fails early (ValueError) when the upper bound diverges
    t, v = check_velocity_data(time_s, lateral_velocity, horizon=float(model_t[-1]))

    def trace(k):
        mt, vs = simulate(k)
        return np.interp(t, mt, vs)

    def sse(k):
        return float(np.sum((trace(k) - v) ** 2))

    grid = np.unique(np.concatenate([[lo], np.geomspace(max(lo, 1.0), hi, grid_points), [hi]]))
    grid_sse = np.array([sse(k) for k in grid])
    i = int(np.argmin(grid_sse))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = minimize_scalar(sse, bounds=(a, b), method="bounded", options={"xatol": 1e-6 * max(b, 1.0)})
    k = float(best.x) if best.fun <= grid_sse[i] else float(grid[i])
    sim = trace(k)
    return FitResult(
        stiffness=k, rms_residual=float(np.sqrt(np.mean((sim - v) ** 2))),
        r_squared=float(1.0 - np.sum((sim - v) ** 2) / max(np.sum((v - v.mean()) ** 2), 1e-300)),
        n_samples=int(t.size),
        time_s=t, observed=v, simulated=sim, grid=grid, grid_sse=grid_sse,
        at_bound=bool(abs(k - lo) <= 1e-3 * max(hi, 1.0) or abs(k - hi) <= 1e-3 * hi),
        settings={"field_gain_n_s_per_m": float(field_gain), "cursor": cursor,
                  "bounds_n_per_m": [lo, hi], "hand": hand},
    )
