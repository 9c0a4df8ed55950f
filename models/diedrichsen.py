"""Diedrichsen 2007's bimanual Euclidean plant (Current Biology, Suppl. eqs S1–S6).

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
[p4_x, p4_y, v4_x, v4_y, f4_x, f4_y] (:data:`SENSOR`), with the sensory noise s.d. 0.02 m,
0.2 m/s, 1 N (:data:`SENSOR_SD`). A, B, H are block-diagonal across hands (S6).

Coordinates: each hand's position is measured from its own start (p_start = 0). The hands sit
side by side, 20 cm apart (:data:`HAND_OFFSET`, used for plots only): the offsets cancel in the
one-cursor error ((pL + pR) - (gL + gR))/2, which is the world cursor error for any
side-by-side layout.

The "true" plant (:func:`perturbed_plant`) adds forces on the perturbed (left) hand that the
controller's internal model — the supplement's system S1–S6 — does not contain (its Kalman
time update assumes no field: step 5 of the simulation loop):

* a velocity-dependent lateral field F_x = b v_y (b > 0 rightward, b < 0 leftward);
  :data:`FIELD_GAIN` b = 5 N·s/m gives a lateral displacement of about 1.6 cm at the fitted
  stiffness. The y motion does not depend on x (A, B and the cost separate the axes), so every
  lateral response is proportional to b and the correction measures
  (:func:`mjofc.tasks.experiments.diedrichsen.correction_measures`) do not depend on it;
* the stiffness k of the perturbed arm, the "mechanical resistance of the arm to the force
  field" (fitted 129.9 N/m): F_x = -k (p_x - p_start,x), on the lateral axis by default. A
  forward spring would pull the hand back with k · 10 cm ≈ 13 N at the target, a load that the
  controller's model does not plan for. The spring acts on the position after the step
  (symplectic Euler, F = -k (p + Δt v)): the undamped spring then neither gains nor loses
  energy, where S1's explicit Euler would add energy at every step (|λ| = sqrt(1 + Δt² k / l)).
  The discrete spring is stable for k < 4 l / Δt² = 20 kN/m; :func:`perturbed_plant` refuses
  larger k. The controller does not know the spring and nothing damps it, so after the
  correction the perturbed hand keeps oscillating laterally at about sqrt(k/l)/2π (2.6 Hz at
  129.9 N/m); the correction measures therefore use the movement period only.

The costs (S7–S9), the solution (S10), the noise-free loop and the correction measures are in
:mod:`mjofc.tasks.experiments.diedrichsen`; the stiffness fit in
:mod:`mjofc.tasks.experiments.stiffness_fit`.
"""

from __future__ import annotations

import numpy as np

from .linear import LinearPlant

__all__ = [
    "DT", "MASS", "TAU_MUSCLE", "TAU_SENSE", "SENSOR_SD", "FIELD_GAIN", "STIFFNESS", "HANDS", "BLOCKS",
    "PER_HAND", "CONTROL", "SENSOR", "HAND_OFFSET",
    "bimanual_system", "perturbed_plant", "field_gain_for", "other_hand", "check_positive",
]

# --- constants (Diedrichsen 2007, Suppl.; chosen values marked) ---------------------------
DT = 0.01                     # s, time step (chosen; the supplement gives none)
MASS = 0.5                    # kg, inertia l at the end point (S1)
TAU_MUSCLE = (0.04, 0.04)     # s, τ1 (h), τ2 (f) (S2)
TAU_SENSE = 0.015             # s, τs (S3)
N_STAGES = 4                  # x(1) .. x(4) (S3–S5)
SENSOR_SD = (0.02, 0.2, 1.0)  # m, m/s, N (simulation loop, step 2)
STIFFNESS = 129.9             # N/m, fitted stiffness of the perturbed arm
FIELD_GAIN = 5.0              # N·s/m, |b| of F_x = ±b v_y (chosen)
HAND_OFFSET = {"L": (-0.10, 0.0), "R": (0.10, 0.0)}  # m, hand starts, 20 cm apart (chosen; plots)
HANDS = ("L", "R")
BLOCKS = ("p", "v", "f", "h", "g", "p2", "v2", "f2", "p3", "v3", "f3", "p4", "v4", "f4")
PER_HAND = 2 * len(BLOCKS)    # 28
CONTROL = {"L": [0, 1], "R": [2, 3]}
SENSOR = {"L": list(range(0, 6)), "R": list(range(6, 12))}


def _index() -> dict:
    index = {}
    for h, hand in enumerate(HANDS):
        base = h * PER_HAND
        for b, name in enumerate(BLOCKS):
            index[f"{hand}.{name}"] = [base + 2 * b, base + 2 * b + 1]
        index[hand] = list(range(base, base + PER_HAND))
    return index


def check_positive(**values):
    """Raise ``ValueError`` naming the first of ``values`` that is not a finite number > 0."""
    for name, v in values.items():
        if not (isinstance(v, (int, float, np.integer, np.floating)) and np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number; got {v!r}")


def other_hand(hand: str) -> str:
    """The other hand of ``hand`` ("L" or "R"; ``ValueError`` for anything else)."""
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
    check_positive(dt=dt, mass=mass, tau1=tau1, tau2=tau2, tau_sense=tau_sense)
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
    other_hand(hand)
    if not (isinstance(field_gain, (int, float, np.integer, np.floating)) and np.isfinite(field_gain)):
        raise ValueError(f"field gain must be a finite number (N·s/m); got {field_gain!r}")
    if not (isinstance(stiffness, (int, float, np.integer, np.floating)) and np.isfinite(stiffness)
            and stiffness >= 0):
        raise ValueError(f"stiffness must be a finite number >= 0 (N/m); got {stiffness!r}")
    if stiffness_axes not in ("x", "xy"):
        raise ValueError(f"stiffness_axes must be 'x' or 'xy'; got {stiffness_axes!r}")
    check_positive(mass=mass)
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
