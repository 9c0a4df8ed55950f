"""Diedrichsen 2007's bimanual experiment on the Euclidean plant (Suppl. S7–S10 and the
simulation loop): costs, the controller's LQG problem, its solution, the noise-free loop on the
true plant and the correction measures. The plant (S1–S6, the field and the arm's stiffness)
is :mod:`mjofc.models.diedrichsen`, whose docstring gives the state layout.

Targets: both g = (0, :data:`REACH` = 10 cm), a forward reach of each hand from its own start.

Costs (S7–S9, :func:`cost_matrices`), weights rising exponentially up to MT = 900 ms (S8)::

    w_p[t] = c_p exp(-(MT - tΔt)/τcost),  w_v[t] = c_v exp(-(MT - tΔt)/τcost),  R = w_u I

τcost = 51 ms, c_p = 40 m⁻², c_v = 5 s²/m², w_u = 5·10⁻⁵ (per time step). Two cursors: each
hand to its own target; one cursor: the cursor (mean of the hands) to the mean target; both:
velocity cost on each hand. N = MT/Δt + 1 = 91 time points, t = 0..90.

Noise (:func:`bimanual_problem`): sensory noise s.d. 0.02 m, 0.2 m/s, 1 N "relative to the state
noise with a standard deviation 1". Reading: the Kalman gain depends only on the ratio of the
two covariances, so the filter is designed with process noise Ωξ = 1² · I on every state and
Ωω = diag(0.02², 0.2², 1²) per axis and hand. (The target states carry no information into the
filter either way: nothing couples them to the sensed states.) The simulated plant
(:func:`true_problem`) has no motor or process noise ("no noise was added to the motor output")
and this sensory noise; the noise-free runs (:func:`field_response`) give the mean traces.

Solution: without multiplicative noise :func:`~mjofc.controllers.lqg.solve_finite_horizon` is
exactly the Riccati recursion S10 plus the Kalman filter, in the library's predictor form
``xhat[t+1] = A xhat + B u + K (y[t] - H xhat)``, ``u[t] = -L[t] xhat[t]``: the command at t
uses readings up to t-1, one step (10 ms) later than the supplement's loop (measurement update
before the command) — small next to the 45-ms filter delay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...controllers.costs import CostBuilder
from ...controllers.lqg import LQGProblem, LinearPolicy, make_problem, solve_finite_horizon
from ...models.diedrichsen import (CONTROL, HANDS, STIFFNESS, bimanual_system, check_positive, other_hand,
                                   perturbed_plant)
from ...models.linear import LinearPlant

__all__ = [
    "MT", "REACH", "COST", "STATE_NOISE_SD", "WORKSPACE",
    "cost_matrices", "bimanual_problem", "true_problem", "solve", "offdiag_gain_ratio",
    "mean_path", "check_closed_loop", "FieldResponse", "field_response", "Corrections", "correction_measures",
]

# --- parameters (Diedrichsen 2007, Suppl.; chosen values marked) --------------------------
MT = 0.9                      # s, maximal movement time (S8)
COST = dict(tau_cost=0.051, c_p=40.0, c_v=5.0, w_u=5e-5)  # S8
REACH = 0.10                  # m, forward reach of each hand ("10 cm", System Model)
STATE_NOISE_SD = 1.0          # the state noise the sensory s.d. are relative to (step 2)
WORKSPACE = 1.0               # m: a mean hand path more than 1 m (ten reaches) from its start has diverged
MOVING_FRACTION = 0.1         # the movement lasts while the forward speed is >= 10 % of its peak


# --- cost (S7–S9) -------------------------------------------------------------------------
def cost_matrices(plant: LinearPlant, cursor: str, *, mt: float = MT, tau_cost: float = COST["tau_cost"],
                  c_p: float = COST["c_p"], c_v: float = COST["c_v"], w_u: float = COST["w_u"]):
    """Q (N, 56, 56) and R (4, 4) of S7–S9 for ``cursor`` "two" or "one"
    (the supplement's ``bimoc_system('costfunction', M, 'cursor', n)``).

    N = MT/Δt + 1 time points; Q[t] carries the S8 weights at time tΔt. Two cursors:
    w_p (|pL - gL|² + |pR - gR|²); one cursor: w_p |(pL + pR)/2 - (gL + gR)/2|²; both add
    w_v (|vL|² + |vR|²); R = w_u I.
    """
    if cursor not in ("one", "two"):
        raise ValueError(f"cursor must be 'one' or 'two'; got {cursor!r}")
    check_positive(mt=mt, tau_cost=tau_cost, c_p=c_p, c_v=c_v, w_u=w_u)
    steps = mt / plant.dt
    if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
        raise ValueError(f"MT = {mt} s must be a whole number of time steps of {plant.dt} s")
    N = int(round(steps)) + 1
    n, ix = plant.n, plant.index
    rise = np.exp(-(mt - np.arange(N) * plant.dt) / tau_cost)
    Ep = np.zeros((4 if cursor == "two" else 2, n))
    for axis in range(2):
        for h, hand in enumerate(HANDS):
            row = 2 * h + axis if cursor == "two" else axis
            w = 1.0 if cursor == "two" else 0.5
            Ep[row, ix[f"{hand}.p"][axis]] = w
            Ep[row, ix[f"{hand}.g"][axis]] = -w
    Ev = np.zeros((4, n))
    Ev[np.arange(4), ix["L.v"] + ix["R.v"]] = 1.0
    Q = CostBuilder(n, N).add_profile(Ep, c_p * rise).add_profile(Ev, c_v * rise).Q
    return Q, w_u * np.eye(4)


def bimanual_problem(cursor: str, *, plant: LinearPlant | None = None, reach: float = REACH,
                     state_noise_sd: float = STATE_NOISE_SD, **cost) -> LQGProblem:
    """The controller's LQG problem for ``cursor`` ("one"/"two"): internal model ``plant``
    (default :func:`bimanual_system`), the S7–S9 cost (``cost``: keywords of
    :func:`cost_matrices`), both hands at rest at their starts with targets ``reach`` ahead,
    Ωξ = state_noise_sd² I, Ωω = diag(sensor_sd²) and S1 = 0 (module docstring)."""
    plant = bimanual_system() if plant is None else plant
    check_positive(reach=reach, state_noise_sd=state_noise_sd)
    Q, R = cost_matrices(plant, cursor, **cost)
    n = plant.n
    x1 = np.zeros(n)
    for hand in HANDS:
        x1[plant.index[f"{hand}.g"]] = (0.0, reach)
    return make_problem(plant.A, plant.B, plant.H, Q, R, x1, np.zeros((n, n)),
                        process_cov=state_noise_sd ** 2 * np.eye(n), sensor_cov=plant.sensor_cov)


def true_problem(problem: LQGProblem, plant: LinearPlant, *, sensory_noise: bool = True) -> LQGProblem:
    """The simulated system, for ``simulate(..., plant=)`` / ``moments(..., plant=)``:
    ``plant``'s A (field, stiffness) with the problem's B, H, cost and start; no process (motor)
    noise; the problem's sensory noise (or none)."""
    return make_problem(plant.A, problem.B, problem.H, problem.Q, problem.R, problem.x1, problem.S1,
                        sensor_cov=problem.sensor_cov if sensory_noise else None)


def solve(problem: LQGProblem) -> LinearPolicy:
    """Riccati (S10) and Kalman gains for ``problem``: one pass of ``solve_finite_horizon``
    (no multiplicative noise). L (N-1, 4, 56), K (N-1, 56, 12)."""
    p = problem
    return solve_finite_horizon(p.A, p.B, p.H, p.Q, p.R, p.x1, p.S1, process_cov=p.process_cov,
                                sensor_cov=p.sensor_cov)


def offdiag_gain_ratio(L: np.ndarray, plant: LinearPlant) -> float:
    """||between-hand blocks|| / ||within-hand blocks|| of L (N-1, 4, 56), Frobenius norms
    over all time steps. Between: left-hand commands on right-hand states and vice versa."""
    ix = plant.index
    between = np.sqrt(sum(np.sum(L[:, CONTROL[h]][:, :, ix[other_hand(h)]] ** 2) for h in HANDS))
    within = np.sqrt(sum(np.sum(L[:, CONTROL[h]][:, :, ix[h]] ** 2) for h in HANDS))
    return float(between / within)


# --- simulation (the supplement's loop, noise free) ---------------------------------------
def mean_path(policy: LinearPolicy, A_true: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free x (N, n) and u (N-1, m) of ``policy`` on a true plant with matrix ``A_true``
    (field, stiffness), the estimator running on the internal model (step 5).

    The mean half of :func:`~mjofc.controllers.linear_sim.moments` without the covariances. On
    the policy's own model the estimate equals the state and x is
    :func:`mjofc.controllers.lqg.mean_path` (the same numbers); on a true plant the estimate
    lags the unmodelled forces, which that function does not model.
    """
    own = policy.problem
    A, B, H = own.A, own.B, own.H
    x = np.zeros((own.N, own.n))
    u = np.zeros((own.N - 1, own.m))
    x[0] = own.x1
    xh = own.x1.copy()
    with np.errstate(over="ignore", invalid="ignore"):
        for t in range(own.N - 1):
            u[t] = -policy.L[t] @ xh
            y = H @ x[t]
            x[t + 1] = A_true @ x[t] + B @ u[t]
            xh = A @ xh + B @ u[t] + policy.K[t] @ (y - H @ xh)
    return x, u


def check_closed_loop(x: np.ndarray, plant: LinearPlant, *, what: str = "") -> None:
    """Raise ``ValueError`` when the mean path x (N, n) has diverged: a value is not finite or a
    hand is more than :data:`WORKSPACE` (1 m, ten reaches) from its start."""
    for hand in HANDS:
        p = np.nan_to_num(x[:, plant.index[f"{hand}.p"]], nan=np.inf)
        dist = np.sqrt(np.sum(np.minimum(p ** 2, 1e300), axis=1))
        bad = ~(dist <= WORKSPACE)
        if bad.any():
            t = int(np.argmax(bad))
            raise ValueError(
                f"the closed loop diverges{' with ' + what if what else ''}: the "
                f"{'left' if hand == 'L' else 'right'} hand is more than {WORKSPACE:g} m from its "
                f"start at t = {t * plant.dt:.2f} s; use a smaller stiffness or field gain")


@dataclass(frozen=True, eq=False)
class FieldResponse:
    """Noise-free mean responses to a field on ``hand`` (all (N, n) state paths).

    base: no field (true plant with the stiffness); field: field and stiffness, the controller
    unaware of both; uncorrected: the field alone on the base run's commands (no feedback, no
    stiffness): the perturbation the corrections are measured against. time (N,) s.
    """

    time: np.ndarray
    base: np.ndarray
    field: np.ndarray
    uncorrected: np.ndarray
    field_gain: float
    stiffness: float
    hand: str


def field_response(policy: LinearPolicy, plant: LinearPlant, *, field_gain: float,
                   stiffness: float = STIFFNESS, hand: str = "L") -> FieldResponse:
    """Run the supplement's loop without noise for one field: see :class:`FieldResponse`.

    ``plant`` is the internal model the policy was built on. Raises ``ValueError`` when the
    closed loop diverges (:func:`check_closed_loop`) or the stiffness is beyond the plant's
    stability limit (:func:`~mjofc.models.diedrichsen.perturbed_plant`).
    """
    what = f"stiffness {stiffness:g} N/m and field gain {field_gain:g} N·s/m"
    base, u = mean_path(policy, perturbed_plant(plant, stiffness=stiffness, hand=hand).A)
    pert, _ = mean_path(policy, perturbed_plant(plant, field_gain=field_gain, stiffness=stiffness,
                                                hand=hand).A)
    check_closed_loop(base, plant, what=what)
    check_closed_loop(pert, plant, what=what)
    A0, B = perturbed_plant(plant, field_gain=field_gain, hand=hand).A, policy.problem.B
    unc = np.zeros_like(base)
    unc[0] = base[0]
    for t in range(len(u)):
        unc[t + 1] = A0 @ unc[t] + B @ u[t]
    return FieldResponse(time=np.arange(policy.N) * plant.dt, base=base, field=pert, uncorrected=unc,
                         field_gain=float(field_gain), stiffness=float(stiffness), hand=hand)


# --- measures -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Corrections:
    """Within- and between-hand correction of one field response (:func:`correction_measures`).

    within, between (dimensionless, positive reduces the task error); peak_ratio: the
    unperturbed hand's largest displacement against the field over the perturbed hand's largest
    displacement along it; window_s: the end of the measurement window; peak_displacement (m).
    """

    within: float
    between: float
    peak_ratio: float
    window_s: float
    peak_displacement: float


def correction_measures(resp: FieldResponse, plant: LinearPlant) -> Corrections:
    """Within- and between-hand correction of the lateral perturbation in ``resp``.

    d_P(t), d_U(t): the lateral (x) displacement of the perturbed and the unperturbed hand from
    the base run, and D0(t) that of the perturbed hand with neither feedback nor stiffness (the
    uncorrected perturbation), all signed so that the field's direction is positive. Sums run
    over the movement, from the start to the last time the base run's forward speed is at least
    10 % of its peak (580 ms at the defaults):

    * within  = 1 - Σ d_P / Σ D0: the fraction of the uncorrected perturbation the perturbed
      hand removes, by its feedback and by the arm's stiffness (the paper counts the mechanical
      resistance as within-hand correction). Positive reduces its cursor's error.
    * between = -Σ d_U / Σ D0: the unperturbed hand's displacement *against* the field in the
      same units. Positive is the direction that reduces the cursor error of the one-cursor
      task (the cursor is the hands' mean); the same sign is used with two cursors, where
      0 means the unperturbed hand does not respond.

    Both are areas under the lateral-velocity traces of Fig. S1C–D integrated once more
    (d = Σ v_x Δt). ``peak_ratio`` = max(-d_U) / max(d_P) gives the between-hand response's
    size relative to the perturbed hand's displacement.
    """
    hand, other = resp.hand, other_hand(resp.hand)
    s = float(np.sign(resp.field_gain))
    if s == 0:
        raise ValueError("the field gain is zero: there is no perturbation to correct")
    ix = plant.index
    vy = resp.base[:, ix[f"{hand}.v"][1]]
    moving = np.flatnonzero(vy >= MOVING_FRACTION * vy.max())
    w = slice(0, int(moving[-1]) + 1)
    px, ux = ix[f"{hand}.p"][0], ix[f"{other}.p"][0]
    dP = s * (resp.field[w, px] - resp.base[w, px])
    dU = s * (resp.field[w, ux] - resp.base[w, ux])
    D0 = s * (resp.uncorrected[w, px] - resp.base[w, px])
    total = D0.sum()
    if not total > 0:
        raise ValueError("the field does not displace the perturbed hand; check the field gain")
    return Corrections(within=float(1 - dP.sum() / total), between=float(-dU.sum() / total),
                       peak_ratio=float(max(-dU.min(), 0.0) / dP.max()),
                       window_s=float(resp.time[w][-1]), peak_displacement=float(dP.max()))
