"""Diedrichsen 2007's bimanual Euclidean model (Current Biology, Suppl. eqs S1–S10).

The supplement's system (S1–S6), per hand and per axis (x lateral, y forward)::

    p[t+1]     = p + Δt v                                    (S1)
    v[t+1]     = v + Δt f / l,        l = 0.5 kg inertia at the end point
    f[t+1]     = f + Δt/τ2 (h - f)                            (S2)  τ1 = τ2 = 40 ms
    h[t+1]     = h + Δt/τ1 (u - h)
    g[t+1]     = g                                            target, a state of its own
    x(j)[t+1]  = x(j) + Δt/τs (x(j-1) - x(j)),  j = 2, 3, 4  (S3)  τs = 15 ms, x ∈ {p, v, f}
    y          = [p(4); v(4); f(4)]                           (S5)  the sensed (delayed) state

S3 is printed for j = 1..4, with x(1) the current state (S4) and no x(0): x(1) is the state of
S1–S2 itself, so the chain has three filter stages x(2)..x(4) and the sensed x(4) lags the
state by about 3 τs = 45 ms. The printed Euler forms are used as printed; with the chosen time
step Δt = 10 ms (the supplement gives none) Δt/τ = 0.25 and 0.67, both stable.

State layout (S4), per hand, each entry an (x, y) pair::

    [p, v, f, h, g, p2, v2, f2, p3, v3, f3, p4, v4, f4]        28 states per hand

left hand first (states 0..27), then the right hand (28..55). ``plant.index`` names each block
``"L.p"``, ``"R.v3"``, ... (indices [x, y]); ``"L"``/``"R"`` list all of a hand's states.
Controls u = [uL_x, uL_y, uR_x, uR_y] (:data:`CONTROL`); sensors, per hand,
[p4_x, p4_y, v4_x, v4_y, f4_x, f4_y] (:data:`SENSOR`). A, B, H are block-diagonal across hands
(S6).

Coordinates and targets: each hand's position is measured from its own start (p_start = 0);
both targets are g = (0, 10 cm), a forward reach. The hands sit side by side, 20 cm apart
(:data:`HAND_OFFSET`, used for plots only): the offsets cancel in the one-cursor error
((pL + pR) - (gL + gR))/2, which is the world cursor error for any side-by-side layout.

The "true" plant (:func:`perturbed_plant`) adds forces on the perturbed (left) hand that the
controller's internal model — the supplement's system S1–S6 — does not contain (its Kalman
time update assumes no field: step 5 of the simulation loop):

* a velocity-dependent lateral field F_x = b v_y (b > 0 rightward, b < 0 leftward);
  :data:`FIELD_GAIN` b = 5 N·s/m gives a lateral displacement of about 1.6 cm at the fitted
  stiffness. The y motion does not depend on x (A, B, Q separate the axes), so every lateral
  response is proportional to b and the correction measures below do not depend on it;
* the stiffness k of the perturbed arm, the "mechanical resistance of the arm to the force
  field" (fitted 129.9 N/m): F_x = -k (p_x - p_start,x), on the lateral axis by default. A
  forward spring would pull the hand back with k · 10 cm ≈ 13 N at the target, a load that the
  controller's model does not plan for. The spring acts on the position after the step
  (symplectic Euler, F = -k (p + Δt v)): the undamped spring then neither gains nor loses
  energy, where S1's explicit Euler would add energy at every step (|λ| = sqrt(1 + Δt² k / l)).
  The discrete spring is stable for k < 4 l / Δt² = 20 kN/m; :func:`perturbed_plant` refuses
  larger k. The controller does not know the spring and nothing damps it, so after the
  correction the perturbed hand keeps oscillating laterally at about sqrt(k/l)/2π (2.6 Hz at
  129.9 N/m); :func:`correction_measures` therefore uses the movement period only.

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

from dataclasses import dataclass, field

import numpy as np

from ..controllers.costs import CostBuilder
from ..controllers.lqg import LQGProblem, LinearPolicy, make_problem, solve_finite_horizon
from .linear import LinearPlant

__all__ = [
    "DT", "MT", "MASS", "REACH", "FIELD_GAIN", "STIFFNESS", "HANDS", "BLOCKS", "CONTROL", "SENSOR",
    "HAND_OFFSET", "MIN_FIT_SAMPLES",
    "bimanual_system", "perturbed_plant", "field_gain_for", "cost_matrices", "bimanual_problem",
    "true_problem", "solve", "mean_path", "check_closed_loop",
    "FieldResponse", "field_response", "Corrections", "correction_measures", "offdiag_gain_ratio",
    "FitResult", "check_velocity_data", "fit_stiffness",
]

# --- constants (Diedrichsen 2007, Suppl.; chosen values marked) ---------------------------
DT = 0.01                     # s, time step (chosen; the supplement gives none)
MT = 0.9                      # s, maximal movement time (S8)
MASS = 0.5                    # kg, inertia l at the end point (S1)
TAU_MUSCLE = (0.04, 0.04)     # s, τ1 (h), τ2 (f) (S2)
TAU_SENSE = 0.015             # s, τs (S3)
N_STAGES = 4                  # x(1) .. x(4) (S3–S5)
SENSOR_SD = (0.02, 0.2, 1.0)  # m, m/s, N (simulation loop, step 2)
STATE_NOISE_SD = 1.0          # the state noise the sensory s.d. are relative to (step 2)
COST = dict(tau_cost=0.051, c_p=40.0, c_v=5.0, w_u=5e-5)  # S8
REACH = 0.10                  # m, forward reach of each hand ("10 cm", System Model)
STIFFNESS = 129.9             # N/m, fitted stiffness of the perturbed arm
FIELD_GAIN = 5.0              # N·s/m, |b| of F_x = ±b v_y (chosen)
HAND_OFFSET = {"L": (-0.10, 0.0), "R": (0.10, 0.0)}  # m, hand starts, 20 cm apart (chosen; plots)
HANDS = ("L", "R")
BLOCKS = ("p", "v", "f", "h", "g", "p2", "v2", "f2", "p3", "v3", "f3", "p4", "v4", "f4")
PER_HAND = 2 * len(BLOCKS)    # 28
CONTROL = {"L": [0, 1], "R": [2, 3]}
SENSOR = {"L": list(range(0, 6)), "R": list(range(6, 12))}
WORKSPACE = 1.0               # m: a mean hand path more than 1 m (ten reaches) from its start has diverged
MOVING_FRACTION = 0.1         # the movement lasts while the forward speed is >= 10 % of its peak
MIN_FIT_SAMPLES = 10


def _index() -> dict:
    index = {}
    for h, hand in enumerate(HANDS):
        base = h * PER_HAND
        for b, name in enumerate(BLOCKS):
            index[f"{hand}.{name}"] = [base + 2 * b, base + 2 * b + 1]
        index[hand] = list(range(base, base + PER_HAND))
    return index


def _check_positive(**values):
    for name, v in values.items():
        if not (isinstance(v, (int, float, np.integer, np.floating)) and np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number; got {v!r}")


def _other(hand: str) -> str:
    if hand not in HANDS:
        raise ValueError(f"hand must be 'L' or 'R'; got {hand!r}")
    return "R" if hand == "L" else "L"


# --- system (S1–S6) -----------------------------------------------------------------------
def bimanual_system(*, dt: float = DT, mass: float = MASS, tau_muscle=TAU_MUSCLE,
                    tau_sense: float = TAU_SENSE, sensor_sd=SENSOR_SD) -> LinearPlant:
    """The supplement's two-hand system, eqs S1–S6 (its ``bimoc_system('system')``).

    Returns a :class:`~mjofc.models.linear.LinearPlant`: A (56, 56), B (56, 4), H (12, 56),
    C (0, 56, 4) (no motor noise), sensor_sd (12,), ``index`` naming the blocks (module
    docstring) and ``dt``. It is also the controller's internal model (no field, no stiffness).
    """
    tau1, tau2 = tau_muscle
    _check_positive(dt=dt, mass=mass, tau1=tau1, tau2=tau2, tau_sense=tau_sense)
    sd = np.asarray(sensor_sd, float)
    if sd.shape != (3,) or not np.all(np.isfinite(sd)) or np.any(sd <= 0):
        raise ValueError(f"sensor_sd must be three positive numbers (m, m/s, N); got {sensor_sd!r}")
    index = _index()
    n = 2 * PER_HAND
    A, B, H = np.zeros((n, n)), np.zeros((n, 4)), np.zeros((12, n))
    I2 = np.eye(2)
    a = dt / tau_sense

    def put(rows, cols, value):
        A[np.ix_(index[rows], index[cols])] += value

    for hand in HANDS:
        def k(name):
            return f"{hand}.{name}"
        put(k("p"), k("p"), I2)
        put(k("p"), k("v"), dt * I2)                      # S1
        put(k("v"), k("v"), I2)
        put(k("v"), k("f"), dt / mass * I2)
        put(k("f"), k("f"), (1 - dt / tau2) * I2)         # S2
        put(k("f"), k("h"), dt / tau2 * I2)
        put(k("h"), k("h"), (1 - dt / tau1) * I2)
        B[np.ix_(index[k("h")], CONTROL[hand])] = dt / tau1 * I2
        put(k("g"), k("g"), I2)                           # targets stay put
        for q in ("p", "v", "f"):                         # S3, stages 2..4
            for j in range(2, N_STAGES + 1):
                prev = q if j == 2 else f"{q}{j - 1}"
                put(k(f"{q}{j}"), k(f"{q}{j}"), (1 - a) * I2)
                put(k(f"{q}{j}"), k(prev), a * I2)
        rows = SENSOR[hand]
        for r, q in enumerate(("p4", "v4", "f4")):        # S5
            H[np.ix_(rows[2 * r:2 * r + 2], index[k(q)])] = I2
    sensor = np.tile(np.repeat(sd, 2), 2)
    return LinearPlant(A=A, B=B, C=np.zeros((0, n, 4)), H=H, sensor_sd=sensor, index=index, dt=dt)


def field_gain_for(direction: str, b: float = FIELD_GAIN) -> float:
    """Signed gain of F_x = gain · v_y: ``"rightward"`` gives +b, ``"leftward"`` -b (N·s/m)."""
    if direction not in ("leftward", "rightward"):
        raise ValueError(f"field direction must be 'leftward' or 'rightward'; got {direction!r}")
    return float(b) if direction == "rightward" else -float(b)


def perturbed_plant(plant: LinearPlant, *, field_gain: float = 0.0, stiffness: float = 0.0,
                    hand: str = "L", stiffness_axes: str = "x", mass: float = MASS) -> LinearPlant:
    """The true plant: ``plant`` plus a lateral field and the arm's stiffness on ``hand``.

    ``field_gain`` b (N·s/m): F_x = b v_y (positive pushes rightward); ``stiffness`` k (N/m):
    F = -k (p + Δt v) on the axes in ``stiffness_axes`` ("x", the default, or "xy"), positions
    from the start (module docstring). Forces enter v as Δt F / l; ``mass`` must be the l the
    plant was built with. Raises ``ValueError`` for a non-finite gain, a negative stiffness or
    one at or above the discrete spring's stability limit 4 l / Δt².
    """
    _other(hand)
    if not (isinstance(field_gain, (int, float, np.integer, np.floating)) and np.isfinite(field_gain)):
        raise ValueError(f"field gain must be a finite number (N·s/m); got {field_gain!r}")
    if not (isinstance(stiffness, (int, float, np.integer, np.floating)) and np.isfinite(stiffness)
            and stiffness >= 0):
        raise ValueError(f"stiffness must be a finite number >= 0 (N/m); got {stiffness!r}")
    if stiffness_axes not in ("x", "xy"):
        raise ValueError(f"stiffness_axes must be 'x' or 'xy'; got {stiffness_axes!r}")
    _check_positive(mass=mass)
    dt = plant.dt
    limit = 4 * mass / dt ** 2
    if stiffness >= limit:
        raise ValueError(f"stiffness {stiffness:g} N/m makes the plant diverge: the discrete spring "
                         f"is unstable at and above 4 l / Δt² = {limit:g} N/m (Δt = {dt:g} s)")
    A = plant.A.copy()
    (px, py), (vx, vy) = plant.index[f"{hand}.p"], plant.index[f"{hand}.v"]
    A[vx, vy] += dt * field_gain / mass
    for p_i, v_i in ((px, vx), (py, vy))[: len(stiffness_axes)]:
        A[v_i, p_i] -= dt * stiffness / mass
        A[v_i, v_i] -= dt * dt * stiffness / mass
    return LinearPlant(A=A, B=plant.B.copy(), C=plant.C.copy(), H=plant.H.copy(),
                       sensor_sd=plant.sensor_sd.copy(), index=dict(plant.index), dt=dt)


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
    _check_positive(mt=mt, tau_cost=tau_cost, c_p=c_p, c_v=c_v, w_u=w_u)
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
    _check_positive(reach=reach, state_noise_sd=state_noise_sd)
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
    between = np.sqrt(sum(np.sum(L[:, CONTROL[h]][:, :, ix[_other(h)]] ** 2) for h in HANDS))
    within = np.sqrt(sum(np.sum(L[:, CONTROL[h]][:, :, ix[h]] ** 2) for h in HANDS))
    return float(between / within)


# --- simulation (the supplement's loop, noise free) ---------------------------------------
def mean_path(policy: LinearPolicy, A_true: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free x (N, n) and u (N-1, m) of ``policy`` on a plant with matrix ``A_true``
    (default: the policy's own model), the estimator running on the internal model (step 5).

    The mean half of :func:`~mjofc.controllers.linear_sim.moments` without the covariances.
    """
    own = policy.problem
    A, B, H = own.A, own.B, own.H
    A_true = A if A_true is None else A_true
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
    stability limit (:func:`perturbed_plant`).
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
    hand, other = resp.hand, _other(resp.hand)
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


# --- stiffness fit ------------------------------------------------------------------------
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
    (e.g. the MuJoCo pair, :mod:`mjofc.tasks.experiments.bimanual`); it replaces the Euclidean plant and must
    raise ``ValueError`` when its closed loop diverges.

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
