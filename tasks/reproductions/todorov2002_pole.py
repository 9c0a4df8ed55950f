"""Todorov & Jordan 2002, Sims 7–10 (Fig. 6): the telescopic "arm" on a vertical pole.

The plant is the MJCF telescopic pole (:mod:`mjofc.models.telescopic_pole`, Suppl. Fig. 1):
M point masses of 1 kg under gravity 9.8 m/s², single-joint elements k−1:k and double-joint
elements k−2:k, 10 N·s/m viscosity, 50 N/m elasticity, rest lengths 0.3 / 0.6 m, one
first-order 40-ms force filter per element, Δt = 10 ms. Its linearization with
``mjd_transitionFD`` is exact (the pole is linear; gravity is carried by the constant-1 state),
so the LQG problem built from it *is* the model, and ``--plant mujoco`` (Sim 7) runs the same
policy on MuJoCo in closed loop. Common parameters (Suppl. §2–3, as built by
:func:`mjofc.tasks.experiments.reaching.pole_targets`, reused here): sensors = the length, velocity and
force of every element with s.d. σs·[0.01 m, 0.1 m/s, 1 N], σs = 0.5; independent 50 %
multiplicative noise per actuator (σu = 0.5); no extra delay; R = r/T·I with r = 0.00002 and T
the number of time points; task error scale 1/(P + 2) for P positional constraints.

**Units of u.** The control u is MuJoCo's ``ctrl``: the commanded element force in newtons (the
actuator has unit DC gain, force' = (u − force)/τ). In T&J's discrete model u enters the filter
directly, f[t+1] = e^{−Δt/τ} f[t] + u[t], so their u is (1 − e^{−Δt/τ}) = 0.221 times ours.
The printed r = 0.00002 is on their u, so here R = r·0.221²/T·I (:data:`EFFORT_R`): the same
model. (Session 1 kept r on our ctrl, 20 times dearer effort; the mean end effector then missed
the Sim 7 targets by 5–8 cm, the "unrealistic negative biases" the notes chose r to avoid; now
by 4–5 mm.) The multiplicative noise is relative (50 % of u) and the same in both.

Time: index k of the N time points is at k·10 ms (k = 0 is the start), as in ``pole_targets``.

Choices (where the paper leaves a number open; each is a module constant):

* Sim 7 targets: P + 0.3, P + 0.3, P − 0.3, P (P = 0.3·M, the start height) at 250 / 500 /
  750 / 1,000 ms, as printed in Suppl. §3. The first two offsets are equal, which may be a
  misprint (an alternating P + 0.3, P − 0.3, … pattern is as plausible); the printed values are
  used. No stopping cost ("stopping at the final target was not required").
* Number of synergies (Fig. 6b) = rank of L[t] (all 4M columns, the constant included) with
  the singular-value tolerance 1e-6 × the largest singular value of L over the whole movement.
  The spectrum has a gap of ~11 decades (the non-zero σ are > 1e-5 of the largest, the rest
  < 1e-15), so any tolerance between 1e-12 and 1e-6 gives the same ranks. The rank bound is
  structural: Sx[t] has rank ≤ the number of targets still ahead, and u[t] reaches a position
  two steps later (u → force → velocity → position), so the rank drops at the control one step
  before each target.
* Sim 7 statistics: s.d. over trials at each time, "averaged over time" over k = 1..N−1 (the
  start is deterministic); "mean range" = max − min over time of the mean.
* Sim 8 indices of performance (M = 2): Cntl = the open-loop controller playing the task-optimal
  controller's mean controls (Suppl. §3); Frc, Jnt, Trj = tracking costs with a target at each
  time step k = 1..100 (P = 100, weight 1/(P + 2)), the force errors scaled by w_f = 0.01
  (Suppl. §2's order-of-magnitude weight for forces); Tar = the Sim 7 task. The main text says
  the five controllers "had identical average behavior": tracking the mean trajectory literally
  does not give that here (at M = 2 the tracking controllers' means miss the task-optimal mean
  by 1.3–1.4 cm (Jnt, Trj) and 1.3 N (Frc), growing with M: they sag under gravity, since the
  effort of holding the masses up weighs against the small per-step tracking weight), so the
  targets are *adjusted* until
  each controller's mean of the tracked level equals the task-optimal mean (to 1e-9) — Suppl.
  §4's iterative target adjustment, solved exactly: for fixed filter gains the mean is an
  affine function of the targets (:func:`mean_target_jacobian`); chord-Newton steps (the first
  Jacobian reused) converge in 4 solves. The adjusted targets lie far from the mean (metres),
  which is what a small tracking weight against a large effort cost requires.
  Variability per level: s.d. over trials, averaged over time and components (Cntl: the noisy
  command that reaches the muscle, u·(1 + σu ε); Frc: actuator forces; Jnt: joint lengths;
  Trj: end effector; Tar: end effector at the four passage times), from the exact moments.
  ``variability_by_index`` converts kinetic levels to cm as the Fig. 6c caption does (divide by
  the variable's average range, multiply by the average joint range; ranges of the task-optimal
  mean); the unconverted numbers and those of the literal (unadjusted) controllers are reported
  too.
* Sim 8 cost ratio: the task's expected total cost (task error + effort, exact moments) of the
  task-optimal controller divided by the task's expected total cost of the joint-trajectory
  tracking controller. Primary: the literal construction of the main text ("a trajectory-
  tracking controller whose desired trajectory matched the average joint trajectory": targets =
  the mean joint lengths); secondary (``cost_ratio_vs_M_matched``): targets adjusted so that its
  mean joint trajectory matches. Observed / reshuffled end-effector variance (Fig. 6f right):
  Var(ΣX_k) / ΣVar(X_k) of the task-optimal controller, averaged over k = 1..N−1.
* Sim 9: target 0.6 + 0.1·sin(2π f t) m at every step k = 1..500 (P = 500), f = 1.5–4 Hz in
  0.1-Hz steps; relative phase as in the Fig. 6e caption (first and last cycle discarded; for
  each local minimum of X1 + X2 the nearest local minimum of X1; 360°·Δt·f, wrapped to
  ±180°), pooled over trials; circular mean and circular s.d. √(−2 ln R). Perturbation at
  f = 2 Hz, t = 2.5 s: N(0, 30²) per control for one step, in T&J's units, i.e. a 30-N s.d. jump
  of each element's force (30 / 0.221 = 136 N on our ``ctrl``), added after the motor noise and
  unknown to the estimator; deviation = perturbed − unperturbed trial on common random numbers,
  RMS over trials, peak over the 500 ms after the kick. (Its ratio intermediate/end effector
  does not depend on the kick's scale.) Beside the trials' phase, the exact phase of the mean
  path (:func:`mean_path_phase`, ``mean_path_phase_deg``): the transition is where X1's mean
  oscillation shrinks to a few millimetres and changes sign (an anti-resonance of X1; 2.5 mm
  at 2.9 Hz against 95 mm at 1.5 Hz), so the trials' minima of a nearly still X1 scatter there.
* Sim 10 (postural, M = 2, hold the end effector at 0.6 m): cost of a law = the Monte Carlo mean
  over 100 trials of 2 s of Σ_{k=100..199} [(1/(P + 2))(z_k − 0.6)² + (r/P)|u_k|²], P = 100
  (the first second discarded), all evaluations of one run on the same noise (common random
  numbers, Ng & Jordan's PEGASUS). The stationary law is u = −L x̂ (24 parameters: 3 × 8, the
  constant column being the feedforward), x̂ from the stationary filter K* of the optimal law;
  the optimal stationary law (L*, K*) is the middle (t = 2 s) of a 4-s finite-horizon LQG with
  the same per-step cost (gains stationary to ~1e-5). Initial law: the optimal open-loop
  (constant) command, from :func:`mjofc.controllers.open_loop.optimal_open_loop` on the same
  4-s problem (its middle value). Nelder–Mead: scipy's default initial simplex (the same
  rule as Matlab's fminsearch: +5 % of non-zero entries, 0.00025 for zero ones), tolerances 0,
  stopped after the evaluation budget (5,000, as in the paper; 5 runs). One evaluation takes
  ~2–4 ms, so the paper's full size (25,000 evaluations) takes 1–2 min on 2 cores and is the
  default; ``--quick`` uses 2 runs of 2,000 evaluations; ``--trials`` sets the trials per
  evaluation (100 as in the paper).
"""

from __future__ import annotations


import numpy as np
import scipy.linalg

from ...controllers.linear_sim import moments, simulate, sqrt_psd
from ...controllers.lqg import ConvergenceError, LinearPolicy, solve_finite_horizon
from ...controllers.open_loop import open_loop_policy, optimal_open_loop
from ..sim.closed_loop import run_closed_loop
from ..outputs.executor import run_map
from ..experiments.reaching import pole_effort, pole_targets
from . import Claim, reproduction

# --- parameters (Suppl. §2–3; choices in the module docstring) ----------------------------
DT = 0.01                              # s
SIGMA = 0.5                            # σs = σu (Sims 7–10)
EFFORT_R = pole_effort(DT)             # r = 0.00002 on T&J's u, expressed on our ctrl; R = r/T·I
TARGET_TIMES = (0.25, 0.5, 0.75, 1.0)  # s (Sim 7)
TARGET_OFFSETS = (0.3, 0.3, -0.3, 0.0)  # m about P = 0.3·M, as printed
SIM7_M = (3, 10)
RANK_RTOL = 1e-6                       # synergy count: σ > 1e-6 · max σ over the movement
W_FORCE = 0.01                         # Suppl. §2 force weight (force errors in N → "m")
RATIO_GROWTH = 1.5                     # Sim 10: reshuffled/observed must grow this much; one
                                       # 100-trial variance has a 14 % s.e. (√(2/99)), a ratio of
                                       # two ≈ 20 %, so 1.5× is > 2 s.e. (default run: 1.51 → 3.40)
LEVELS = ("Cntl", "Frc", "Jnt", "Trj", "Tar")
SIM8_M = 2
SWEEP_M = tuple(range(1, 21))
SWEEP_M_QUICK = (1, 2, 3, 4, 6, 8)
SIN_CENTER, SIN_AMPLITUDE, SIN_STEPS = 0.6, 0.1, 500
FREQS = tuple(np.round(np.arange(1.5, 4.0001, 0.1), 2))
FREQS_QUICK = tuple(np.round(np.arange(1.5, 4.0001, 0.25), 2))
KICK_FREQ, KICK_TIME, KICK_FORCE_SD, KICK_WINDOW = 2.0, 2.5, 30.0, 0.5   # Hz, s, N, s
POSTURE_HEIGHT, POSTURE_STEPS, POSTURE_SKIP = 0.6, 200, 100              # m, steps, steps
POSTURE_DESIGN_STEPS = 401             # 4-s horizon for the stationary optimum
EVALUATIONS, RUNS = 5000, 5            # Sim 10 (paper)
EVALUATIONS_QUICK, RUNS_QUICK = 2000, 2
CURVE_EVERY = 50                       # Sim 10 curves: every 50 evaluations


def _processes(ctx):
    return 1 if ctx.quick else None


# --- model --------------------------------------------------------------------------------
def pole(M: int, *, sigma: float = SIGMA):
    """The Sim 7 task on the MJCF pole (:func:`pole_targets`): model, LQG model, optimal policy."""
    return pole_targets(M, times=TARGET_TIMES, offsets=TARGET_OFFSETS, sigma=sigma, effort=EFFORT_R)


def level_rows(lqg, M: int) -> dict:
    """Rows E with E x = the absolute value of each level's variables (through MuJoCo sensors):
    ``"Frc"`` the element forces (2M − 1), ``"Jnt"`` the joint lengths X_1..X_M, ``"Trj"`` the
    end-effector height (1 row)."""
    elems = [f"single{k}" for k in range(1, M + 1)] + [f"double{k}" for k in range(2, M + 1)]
    return {"Frc": np.vstack([lqg.quantity(f"force_{e}") for e in elems]),
            "Jnt": np.vstack([lqg.quantity(f"len_single{k}") for k in range(1, M + 1)]),
            "Trj": lqg.quantity("hand_pos", [2])}


def target_steps() -> list[int]:
    """Time indices of the Sim 7 passage times (25, 50, 75, 100)."""
    return [int(round(t / DT)) for t in TARGET_TIMES]


# --- Sim 7 analysis -----------------------------------------------------------------------
def synergy_rank(L: np.ndarray, rtol: float = RANK_RTOL) -> np.ndarray:
    """Rank of each L[t] (N-1, m, n): singular values above ``rtol`` × the largest singular
    value of L over all t."""
    s = np.linalg.svd(np.asarray(L, float), compute_uv=False)
    top = s.max()
    if top == 0:
        return np.zeros(len(s), int)
    return (s > rtol * top).sum(axis=1)


def synergies(L: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """|left singular vectors| (N-1, m, max rank) of each L[t], unit length, zero beyond its rank
    (Fig. 6b's greyscale: the actuator weights of each synergy)."""
    U, s, _ = np.linalg.svd(L)
    r = int(rank.max())
    W = np.abs(U[:, :, :r])
    for t, k in enumerate(rank):
        W[t, :, k:] = 0.0
    return W


def joint_stats(x: np.ndarray, E: dict) -> dict:
    """Means and s.d. over trials (ddof 1) of the joints and the end effector from states x
    (trials, N, n)."""
    J = x @ E["Jnt"].T              # (trials, N, M)
    z = x @ E["Trj"][0]             # (trials, N)
    return {"jnt_mean": J.mean(0), "jnt_sd": J.std(0, ddof=1),
            "ee_mean": z.mean(0), "ee_sd": z.std(0, ddof=1)}


def drops_follow_targets(rank: np.ndarray, steps) -> tuple[bool, list[int]]:
    """True when the rank is non-increasing, every drop is by one, and there is one drop per
    target, at most two steps before it (u[t] reaches a position at t + 2)."""
    r = np.asarray(rank)
    d = np.flatnonzero(np.diff(r) != 0) + 1
    ok = bool(np.all(np.diff(r) <= 0) and np.all(np.diff(r)[d - 1] == -1) and len(d) == len(steps))
    ok = ok and all(s - 2 <= t <= s for t, s in zip(d, steps))
    return ok, [int(t) for t in d]


# --- Sim 8: tracking controllers with matched means ---------------------------------------
def tracking_Q(n: int, N: int, E: np.ndarray, times, targets: np.ndarray, const: int,
               weight: float) -> np.ndarray:
    """Q (N, n, n) of Σ_j weight·|E x[times[j]] − targets[j]|² (targets through the constant)."""
    Q = np.zeros((N, n, n))
    for j, t in enumerate(times):
        Et = E.copy()
        Et[:, const] -= targets[j]
        Q[t] += weight * Et.T @ Et
    return Q


def _solve(problem, Q, rtol=1e-10):
    return solve_finite_horizon(problem.A, problem.B, problem.H, Q, problem.R, problem.x1, problem.S1,
                                C=problem.C, sensor_cov=problem.sensor_cov, process_cov=problem.process_cov,
                                rtol=rtol)


def mean_target_jacobian(problem, K: np.ndarray, E: np.ndarray, times, const: int, weight: float):
    """d(E x_mean[times]) / d(targets) for the tracking cost of :func:`tracking_Q`, with the
    filter gains K fixed (then the mean is affine in the targets).

    For fixed K, only the constant column of Sx (rows other than the constant) depends on the
    targets, linearly: v[t] = q[t] + A'(v[t+1] − Sx[t+1] B G⁻¹ B' v[t+1]) with
    G = R + B'Sx B + Σ C'(Sx + Se)C, and the constant column of L[t] moves by G⁻¹B'δv[t+1].
    Returns (L, J) with L the backward pass's gains (a check against the solver) and
    J (len(times)·k, len(times)·k), targets flattened time-major. No state-dependent sensor
    noise (D) and no process noise in the control law's terms are assumed (the pole has none).
    """
    A, B, H, R, Q, Cs = problem.A, problem.B, problem.H, problem.R, problem.Q, problem.C
    if problem.D.shape[0]:
        raise ValueError("mean_target_jacobian: state-dependent sensor noise is not supported")
    N, n, m = problem.N, problem.n, problem.m
    Ct = np.swapaxes(Cs, 1, 2)
    k, T = E.shape[0], len(times)
    col = {int(t): j for j, t in enumerate(times)}
    Enc = E.copy()
    Enc[:, const] = 0.0

    def dq(t):
        d = np.zeros((n, T * k))
        if t in col:
            j = col[t]
            d[:, j * k:(j + 1) * k] = -weight * Enc.T
        return d

    L = np.zeros((N - 1, m, n))
    dl = np.zeros((N - 1, m, T * k))
    Sx, Se, dv = Q[N - 1].copy(), np.zeros((n, n)), dq(N - 1)
    for t in range(N - 2, -1, -1):
        G = R + B.T @ Sx @ B
        if Cs.shape[0]:
            G = G + (Ct @ (Sx + Se) @ Cs).sum(axis=0)
        GB = np.linalg.solve(G, B.T)
        L[t] = GB @ Sx @ A
        dl[t] = GB @ dv
        dv = dq(t) + A.T @ (dv - Sx @ (B @ dl[t]))
        dv[const] = 0.0
        AKH = A - K[t] @ H
        Se = A.T @ Sx @ B @ L[t] + AKH.T @ Se @ AKH
        Sx = Q[t] + A.T @ Sx @ (A - B @ L[t])
    dx = np.zeros((n, T * k))
    J = np.zeros((T, k, T * k))
    for t in range(N):
        if t in col:
            J[col[t]] = Enc @ dx
        if t < N - 1:
            dx = (A - B @ L[t]) @ dx - B @ dl[t]
    return L, J.reshape(T * k, T * k)


def matched_tracking(problem, E: np.ndarray, times, desired: np.ndarray, const: int, weight: float, *,
                     tol: float = 1e-9, max_iter: int = 20):
    """The optimal tracking controller whose mean of E x at ``times`` equals ``desired``
    (len(times), k): Newton steps on the targets (exact for fixed K), re-solving the LQG
    problem after each. Returns (policy, targets, max residual, solves)."""
    targets = np.array(desired, float)
    solver = None
    for it in range(1, max_iter + 1):
        pol = _solve(problem, tracking_Q(problem.n, problem.N, E, times, targets, const, weight))
        res = (desired - pol.x_mean[list(times)] @ E.T).ravel()
        err = float(np.abs(res).max())
        if err < tol:
            return pol, targets, err, it
        if solver is None:  # chord method: the Jacobian of the first K serves every step
            solver = _jacobian_solver(mean_target_jacobian(pol.problem, pol.K, E, times, const, weight)[1])
        targets = targets + solver(res).reshape(targets.shape)
    return pol, targets, err, max_iter


def _jacobian_solver(J: np.ndarray):
    """A solver for J δ = r. Rows that are identically zero (means no target can move, e.g. a
    position one step after the start) are dropped with the targets of the same index, and the
    square rest is LU-factorized once; a least-squares solve is the fallback if it is singular."""
    zero = np.abs(J).max(axis=1) <= 1e-12 * np.abs(J).max()
    keep = ~zero
    Jr = J[np.ix_(keep, keep)]
    lu = scipy.linalg.lu_factor(Jr, check_finite=False)
    if np.abs(np.diag(lu[0])).min() > 1e-12 * np.abs(np.diag(lu[0])).max():
        def solve(r):
            d = np.zeros(J.shape[1])
            d[keep] = scipy.linalg.lu_solve(lu, r[keep], check_finite=False)
            return d
        return solve
    return lambda r: scipy.linalg.lstsq(J, r, cond=1e-12)[0]


def literal_tracking(problem, E, times, desired, const, weight):
    """The tracking controller whose targets are ``desired`` itself (no adjustment)."""
    return _solve(problem, tracking_Q(problem.n, problem.N, E, times, desired, const, weight))


def level_variability(policy, task_problem, E: dict, sigma_u: float = SIGMA) -> np.ndarray:
    """Exact s.d. on the five levels (Cntl, Frc, Jnt, Trj, Tar) under ``policy`` on the task's
    plant, each averaged over time and components (raw units: N, N, m, m, m)."""
    mo = moments(policy, plant=task_problem)
    cov = mo.x_cov
    var = {k: np.einsum("ij,tjk,ik->ti", Ek, cov, Ek) for k, Ek in E.items()}
    second = np.einsum("tii->ti", mo.u_second)
    noisy = (1 + sigma_u ** 2) * second - mo.u_mean ** 2       # Var(u (1 + σ ε))
    steps = target_steps()
    return np.array([np.sqrt(np.clip(noisy, 0, None)).mean(),
                     np.sqrt(var["Frc"][1:]).mean(), np.sqrt(var["Jnt"][1:]).mean(),
                     np.sqrt(var["Trj"][1:, 0]).mean(), np.sqrt(var["Trj"][steps, 0]).mean()])


def level_variability_mc(policy, task_problem, E: dict, trials: int, rng) -> np.ndarray:
    """The same five numbers from a linear Monte Carlo (noisy command: pinv(B)(x[t+1] − A x[t]))."""
    sim = simulate(policy, trials, rng, plant=task_problem)
    x = sim.x
    un = (x[:, 1:] - x[:, :-1] @ task_problem.A.T) @ np.linalg.pinv(task_problem.B).T
    sd = lambda a: a.std(0, ddof=1)
    steps = target_steps()
    z = x @ E["Trj"][0]
    return np.array([sd(un).mean(), sd(x @ E["Frc"].T)[1:].mean(), sd(x @ E["Jnt"].T)[1:].mean(),
                     sd(z)[1:].mean(), sd(z)[steps].mean()])


def five_indices(M: int = SIM8_M, *, matched: bool = True):
    """The five controllers of Fig. 6c (dict level -> policy), their mean deviation from the
    task-optimal mean on their own level, the task problem and the level rows."""
    reach = pole(M)
    p, lqg = reach.policy, reach.lqg
    prob, c, N = p.problem, lqg.blocks["const"].start, p.N
    E = level_rows(lqg, M)
    times = list(range(1, N))
    weight = 1.0 / (len(times) + 2)
    mo = moments(p)
    pols, dev = {"Cntl": open_loop_policy(prob, mo.u_mean)}, {"Cntl": 0.0}
    for name, scale in (("Frc", W_FORCE), ("Jnt", 1.0), ("Trj", 1.0)):
        Es = scale * E[name]
        desired = p.x_mean[times] @ Es.T
        pol = (matched_tracking(prob, Es, times, desired, c, weight)[0] if matched
               else literal_tracking(prob, Es, times, desired, c, weight))
        pols[name] = pol
        dev[name] = float(np.abs(pol.x_mean[times] @ E[name].T - p.x_mean[times] @ E[name].T).max())
    pols["Tar"], dev["Tar"] = p, 0.0
    return pols, dev, prob, E, reach


def caption_scale(policy, E: dict, u_mean: np.ndarray) -> np.ndarray:
    """Fig. 6c caption: kinetic levels × (average joint range / the variable's average range)
    (ranges over time of the task-optimal mean); kinematic levels × 1. Then × 100 (cm)."""
    xm = policy.x_mean
    jr = np.ptp(xm @ E["Jnt"].T, axis=0).mean()
    fr = np.ptp(xm @ E["Frc"].T, axis=0).mean()
    ur = np.ptp(u_mean, axis=0).mean()
    return 100 * np.array([jr / ur, jr / fr, 1.0, 1.0, 1.0])


def _sweep_point(M: int) -> dict:
    """One M of the Fig. 6f-right sweep (module level: picklable)."""
    reach = pole(M)
    p, lqg = reach.policy, reach.lqg
    prob, c, N = p.problem, lqg.blocks["const"].start, p.N
    E = level_rows(lqg, M)
    times = list(range(1, N))
    weight = 1.0 / (len(times) + 2)
    desired = p.x_mean[times] @ E["Jnt"].T
    mo = moments(p)
    cov = mo.x_cov[1:]
    observed = float(np.einsum("i,tij,j->t", E["Trj"][0], cov, E["Trj"][0]).mean())
    reshuffled = float(np.einsum("ki,tij,kj->t", E["Jnt"], cov, E["Jnt"]).mean())
    lit = literal_tracking(prob, E["Jnt"], times, desired, c, weight)
    cost_lit = moments(lit, plant=prob).expected_cost
    try:
        mat, _, resid, solves = matched_tracking(prob, E["Jnt"], times, desired, c, weight)
        cost_mat = moments(mat, plant=prob).expected_cost
    except ConvergenceError:
        cost_mat, resid, solves = float("nan"), float("nan"), 0
    return {"M": M, "cost_optimal": float(p.expected_cost), "cost_tracking": float(cost_lit),
            "cost_tracking_matched": float(cost_mat), "observed": observed, "reshuffled": reshuffled,
            "tracking_mean_dev": float(np.abs(lit.x_mean[times] @ E["Jnt"].T - desired).max()),
            "matched_residual": float(resid), "matched_solves": int(solves)}


def _spearman(x, y) -> float:
    from scipy.stats import spearmanr
    return float(spearmanr(x, y).statistic)


# --- Sim 9: sinusoid tracking -------------------------------------------------------------
def sinusoid_policy(freq: float, M: int = 2):
    """Optimal controller for tracking 0.6 + 0.1 sin(2π f t) m with the end effector, a target at
    each of 500 steps (weight 1/(P + 2), P = 500), no stopping."""
    reach = pole(M)
    lqg = reach.lqg
    N = SIN_STEPS + 1
    Q = np.zeros((N, lqg.n, lqg.n))
    w = 1.0 / (SIN_STEPS + 2)
    for k in range(1, N):
        E = lqg.error("hand_pos", SIN_CENTER + SIN_AMPLITUDE * np.sin(2 * np.pi * freq * k * DT), [2])
        Q[k] = w * E.T @ E
    prob = lqg.problem(Q, EFFORT_R / N * np.eye(lqg.m))
    return _solve(prob, prob.Q, rtol=1e-12), reach


def _local_minima(a: np.ndarray) -> np.ndarray:
    return np.flatnonzero((a[1:-1] < a[:-2]) & (a[1:-1] < a[2:])) + 1


def relative_phase(x1: np.ndarray, ee: np.ndarray, freq: float, dt: float = DT) -> np.ndarray:
    """Fig. 6e caption: for each local minimum of the end effector (first and last cycle
    discarded), the nearest local minimum of X1; phase 360°·(t_X1 − t_ee)·f wrapped to ±180°.
    x1, ee (trials, N). Returns all phases (degrees), pooled over trials."""
    N = ee.shape[1]
    period = 1.0 / freq
    t = np.arange(N) * dt
    out = []
    for a, b in zip(x1, ee):
        mb = _local_minima(b)
        mb = mb[(t[mb] >= period) & (t[mb] <= t[-1] - period)]
        ma = _local_minima(a)
        if len(ma) == 0 or len(mb) == 0:
            continue
        j = ma[np.abs(ma[None, :] - mb[:, None]).argmin(axis=1)]
        out.append((360.0 * (j - mb) * dt * freq + 180.0) % 360.0 - 180.0)
    return np.concatenate(out) if out else np.zeros(0)


def circular_stats(deg: np.ndarray) -> tuple[float, float]:
    """Circular mean (degrees, ±180) and circular s.d. √(−2 ln R) (degrees)."""
    z = np.exp(1j * np.deg2rad(deg)).mean()
    R = max(abs(z), 1e-300)
    return float(np.rad2deg(np.angle(z))), float(np.rad2deg(np.sqrt(-2 * np.log(R))))


def _phase_point(args) -> dict:
    freq, trials, seed = args
    pol, reach = sinusoid_policy(freq)
    E = level_rows(reach.lqg, 2)
    sim = simulate(pol, trials, np.random.default_rng(seed))
    ph = relative_phase(sim.x @ E["Jnt"][0], sim.x @ E["Trj"][0], freq)
    mean, sd = circular_stats(ph)
    x1m, eem = (pol.x_mean @ E["Jnt"][0])[100:400], (pol.x_mean @ E["Trj"][0])[100:400]
    return {"freq": float(freq), "phase": mean, "sd": sd, "n": int(len(ph)),
            "amp_x1": float(np.ptp(x1m)), "amp_ee": float(np.ptp(eem)),
            "mean_phase": mean_path_phase(x1m, eem, freq)}


def mean_path_phase(x1, ee, freq: float) -> float:
    """Lag (deg, ±180) of the mean X1 oscillation behind the mean end effector's at ``freq``
    (the sign of :func:`relative_phase`): minus the angle of the ratio of their Fourier
    components at f over the samples given (whole cycles, Δt = DT). Exact and noise-free: the
    phase of the mean response, about which the trial-by-trial minima of Fig. 6e's method
    fluctuate."""
    w = np.exp(-2j * np.pi * freq * DT * np.arange(len(x1)))
    a1, ae = (np.asarray(x1, float) - np.mean(x1)) @ w, (np.asarray(ee, float) - np.mean(ee)) @ w
    return float(-np.degrees(np.angle(a1 / ae)))


def simulate_kicked(policy: LinearPolicy, n_trials: int, rng: np.random.Generator, kicks: np.ndarray):
    """Linear Monte Carlo of ``policy`` on its own model with additive control perturbations
    ``kicks`` (n_trials, N-1, m) that the estimator does not know (added after the motor noise).
    Same draws, in the same order, as :func:`mjofc.controllers.linear_sim.simulate` (so zero
    kicks reproduce it); no process or internal noise, no state-dependent sensor noise."""
    prob = policy.problem
    if prob.D.shape[0] or np.any(prob.process_cov) or np.any(prob.internal_cov):
        raise ValueError("simulate_kicked supports control-dependent motor noise and sensor noise only")
    T, N, n = int(n_trials), prob.N, prob.n
    A, B, H, C = prob.A, prob.B, prob.H, prob.C
    Gw = sqrt_psd(prob.sensor_cov)
    x = np.empty((T, N, n))
    x[:, 0] = prob.x1 + rng.standard_normal((T, n)) @ sqrt_psd(prob.S1).T
    xt, xh = x[:, 0].copy(), np.tile(prob.x1, (T, 1))
    for t in range(N - 1):
        u = xh @ -policy.L[t].T + policy.l[t]
        y = xt @ H.T + rng.standard_normal((T, H.shape[0])) @ Gw.T
        xn = xt @ A.T + u @ B.T
        for Ci in C:
            xn += rng.standard_normal((T, 1)) * (u @ Ci.T)
        xn += kicks[:, t] @ B.T
        xh = xh @ A.T + u @ B.T + (y - xh @ H.T) @ policy.K[t].T
        xt = xn
        x[:, t + 1] = xt
    return x


def force_kick_on_ctrl(lqg) -> float:
    """Factor from a force jump (T&J's u, N) to our ``ctrl`` (N): 1 / (1 − e^{−Δt/τ}), read from
    the model's B (the activation rows of B are 1 − e^{−Δt/τ})."""
    act = lqg.blocks["act"]
    g = np.diag(lqg.B[act])
    if not np.allclose(g, g[0]):
        raise ValueError("the actuators have different filter gains")
    return float(1.0 / g[0])


# --- Sim 10: learning a postural feedback law ---------------------------------------------
def posture_design(M: int = 2):
    """The postural task: LQG model, per-step Q and R, the optimal stationary law (L*, K*), and
    the optimal open-loop constant command. Returns a dict."""
    reach = pole(M)
    lqg = reach.lqg
    P = POSTURE_STEPS - POSTURE_SKIP
    w, R = 1.0 / (P + 2), EFFORT_R / P * np.eye(lqg.m)
    E = lqg.error("hand_pos", POSTURE_HEIGHT, [2])
    Qs = w * E.T @ E
    prob = lqg.problem(np.repeat(Qs[None], POSTURE_DESIGN_STEPS, axis=0), R)
    pol = _solve(prob, prob.Q, rtol=1e-12)
    mid, q1, q3 = POSTURE_DESIGN_STEPS // 2, POSTURE_DESIGN_STEPS // 4 + 50, 3 * POSTURE_DESIGN_STEPS // 4 - 50
    L, K = pol.L[mid], pol.K[mid]
    stationarity = max(np.abs(pol.L[q1] - pol.L[q3]).max() / np.abs(L).max(),
                       np.abs(pol.K[q1] - pol.K[q3]).max() / np.abs(K).max())
    u_ol = optimal_open_loop(prob).l[mid]
    L0 = np.zeros_like(L)
    L0[:, lqg.blocks["const"].start] = -u_ol
    rows = level_rows(lqg, M)
    return {"lqg": lqg, "problem": prob, "L_opt": L, "K_opt": K, "L_open": L0, "u_open": u_ol,
            "stationarity": float(stationarity), "w": w, "r": EFFORT_R / P, "E_err": E[0],
            "E_jnt": rows["Jnt"], "E_ee": rows["Trj"][0]}


class PostureEvaluator:
    """Monte Carlo cost of a stationary law u = −L x̂ (x̂ from the fixed filter K*) on the
    postural task, on fixed noise draws (common random numbers): ``trials`` trials of
    ``POSTURE_STEPS`` steps, the first ``POSTURE_SKIP`` discarded. ``__call__(L)`` returns
    (cost, observed end-effector variance, reshuffled variance), both variances averaged over
    the kept steps."""

    def __init__(self, design: dict, trials: int, rng: np.random.Generator):
        prob = design["problem"]
        A, B, H, K = prob.A, prob.B, prob.H, design["K_opt"]
        m = B.shape[1]
        # independent multiplicative noise: C_i = σ_i B[:, i] e_i', so the noisy command is u·(1 + σ ε)
        sig = np.array([Ci[:, i] @ B[:, i] / (B[:, i] @ B[:, i]) for i, Ci in enumerate(prob.C)])
        expected = np.stack([sig[i] * np.outer(B[:, i], np.eye(m)[i]) for i in range(len(sig))])
        if len(prob.C) != m or not np.allclose(prob.C, expected):
            raise ValueError("PostureEvaluator expects independent multiplicative noise per actuator")
        self.sigma = sig
        steps = POSTURE_STEPS
        sensor = rng.standard_normal((steps, trials, H.shape[0])) @ sqrt_psd(prob.sensor_cov).T
        self.gain = 1.0 + rng.standard_normal((steps, trials, m)) * self.sigma
        self.sensor_K = sensor @ K.T
        self.AT, self.BT, self.HKT = A.T.copy(), B.T.copy(), (K @ H).T.copy()
        self.AKHT = (A - K @ H).T.copy()
        self.x0 = np.tile(prob.x1, (trials, 1))
        self.d = design
        self.trials = trials

    def __call__(self, L: np.ndarray):
        d, skip, steps = self.d, POSTURE_SKIP, POSTURE_STEPS
        LT = -np.asarray(L, float).T
        Fh = self.AKHT + LT @ self.BT
        x, xh = self.x0.copy(), self.x0.copy()
        cost = 0.0
        keep = steps - skip
        ee, jnt = np.empty((keep, self.trials)), np.empty((keep, self.trials, d["E_jnt"].shape[0]))
        with np.errstate(over="ignore", invalid="ignore"):
            for t in range(steps):
                u = xh @ LT
                if t >= skip:
                    e = x @ d["E_err"]
                    cost += d["w"] * (e @ e) + d["r"] * np.einsum("ij,ij->", u, u)
                    ee[t - skip] = e
                    jnt[t - skip] = x @ d["E_jnt"].T
                xn = x @ self.AT + (u * self.gain[t]) @ self.BT
                xh = xh @ Fh + x @ self.HKT + self.sensor_K[t]
                x = xn
        cost = cost / self.trials
        if not np.isfinite(cost):
            return np.inf, np.inf, np.inf
        return float(cost), float(ee.var(1, ddof=1).mean()), float(jnt.var(1, ddof=1).sum(1).mean())


def _learning_run(args) -> dict:
    """One Nelder–Mead run of Sim 10 (module level: picklable)."""
    import scipy.optimize
    evaluations, trials, seed = args
    design = posture_design()
    ev = PostureEvaluator(design, trials, np.random.default_rng(seed))
    shape = design["L_open"].shape
    hist = []

    def f(p):
        v = ev(p.reshape(shape))
        hist.append(v)
        return v[0]

    res = scipy.optimize.minimize(f, design["L_open"].ravel(), method="Nelder-Mead",
                                  options=dict(maxfev=evaluations, maxiter=10 * evaluations, xatol=0.0, fatol=0.0))
    h = np.array(hist[:evaluations])
    best = np.minimum.accumulate(h[:, 0])
    arg = np.zeros(len(h), int)                 # the best law so far, evaluation by evaluation
    for i in range(1, len(h)):
        arg[i] = i if h[i, 0] < h[arg[i - 1], 0] else arg[i - 1]
    marks = np.unique(np.r_[np.arange(0, len(h), CURVE_EVERY), len(h) - 1])
    opt = ev(design["L_opt"])
    return {"evaluations": int(len(h)), "marks": marks + 1, "cost": best[marks],
            "observed": h[arg[marks], 1], "reshuffled": h[arg[marks], 2],
            "cost_initial": float(h[0, 0]), "cost_final": float(best[-1]),
            "observed_initial": float(h[0, 1]), "reshuffled_initial": float(h[0, 2]),
            "cost_optimal": opt[0], "observed_optimal": opt[1], "reshuffled_optimal": opt[2],
            "stationarity": design["stationarity"], "message": str(res.message)}


# --- figures ------------------------------------------------------------------------------
def _fig_sim7(ctx, st3, rank10, syn10, M_plant):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), gridspec_kw=dict(width_ratios=[1.2, 1, 1.2]))
    t = np.arange(st3["ee_mean"].shape[0]) * DT * 1000
    ax = axes[0]
    colors = ("tab:blue", "tab:orange", "tab:green")
    for k in range(3):
        m, s = st3["jnt_mean"][:, k], st3["jnt_sd"][:, k]
        ax.plot(t, m, color=colors[k], lw=2, label=f"$X_{k + 1}$")
        ax.fill_between(t, m - 1.96 * s, m + 1.96 * s, color=colors[k], alpha=0.25)
    m, s = st3["ee_mean"], st3["ee_sd"]
    ax.plot(t, m, color="k", lw=2, label="end effector")
    ax.fill_between(t, m - 1.96 * s, m + 1.96 * s, color="k", alpha=0.2)
    P = 0.3 * st3["jnt_mean"].shape[1]
    ax.plot(np.array(TARGET_TIMES) * 1000, P + np.array(TARGET_OFFSETS), "rs", ms=6, label="targets")
    ax.set_xlabel("time (ms)"), ax.set_ylabel("length / height (m)")
    ax.set_title(f"a: M = 3, means and 95 % bands ({M_plant})", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1]
    ax.step(t[:-1], rank10, where="post", color="k")
    for s_ in TARGET_TIMES:
        ax.axvline(s_ * 1000, color="r", ls=":", lw=1)
    ax.set_ylim(-0.2, 5), ax.set_xlabel("time (ms)"), ax.set_ylabel("rank of $L_t$ (synergies)")
    ax.set_title(f"b: M = 10, number of synergies (tol {RANK_RTOL:g}·max σ)", fontsize=10)
    ax = axes[2]
    r = syn10.shape[2]
    img = np.concatenate([syn10[:, :, j].T for j in range(r)], axis=0)
    ax.imshow(img, aspect="auto", cmap="gray_r", extent=[0, t[-2], img.shape[0], 0], interpolation="nearest")
    for j in range(1, r):
        ax.axhline(j * syn10.shape[1], color="tab:red", lw=1)
    ax.set_xlabel("time (ms)"), ax.set_ylabel("synergy 1 … %d (19 actuator weights each)" % r)
    ax.set_title("b: |singular vectors| of $L_t$", fontsize=10)
    fig.suptitle("Sim 7 (Fig. 6a, b): telescopic pole, four targets")
    ctx.save_figure(fig, "sim7")


def _fig_sim8(ctx, var_cm, sweep):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    ax = axes[0]
    x = np.arange(5)
    for i, name in enumerate(LEVELS):
        ax.plot(x, var_cm[i], "o-", label=f"index = {name}")
    for j in range(5):
        i = int(np.argmin(var_cm[:, j]))
        ax.plot(j, var_cm[i, j], "ko", mfc="none", ms=12)
    ax.set_xticks(x, LEVELS), ax.set_yscale("log"), ax.set_xlabel("level of description")
    ax.set_ylabel("variability (cm; kinetic levels converted)"), ax.legend(fontsize=7)
    ax.set_title("c: M = 2, variability by index (○ = minimum per level)", fontsize=10)
    Ms = [s["M"] for s in sweep]
    ax = axes[1]
    ax.plot(Ms, [s["cost_optimal"] / s["cost_tracking"] for s in sweep], "ko-", label="literal targets")
    ax.plot(Ms, [s["cost_optimal"] / s["cost_tracking_matched"] for s in sweep], "s--", color="0.5",
            label="matched mean")
    ax.plot([1, 20], [0.9, 0.22], "r^", label="paper (M = 1, 20)")
    ax.set_xlabel("M"), ax.set_ylabel("cost optimal / cost joint tracking"), ax.legend(fontsize=7)
    ax.set_title("Sim 8: cost ratio (literal tracker; a tracker whose mean matches\n"
                 "the task-optimal mean costs about the same: the fall is the mean mismatch)", fontsize=8)
    ax = axes[2]
    ax.plot(Ms, [1e4 * s["observed"] for s in sweep], "ko-", label="observed")
    ax.plot(Ms, [1e4 * s["reshuffled"] for s in sweep], "o--", color="0.5", label="reshuffled")
    ax.set_xlabel("M"), ax.set_ylabel("end-effector variance (cm²)"), ax.legend(fontsize=8)
    ax.set_title("f (right): redundancy exploitation vs M", fontsize=10)
    fig.suptitle("Sim 8 (Fig. 6c, 6f right): controlled parameters and mechanical complexity")
    ctx.save_figure(fig, "sim8")


def _fig_sim9(ctx, t, dev1, deve, sample, freqs, phase, sd, amp_x1, amp_ee, mean_phase):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    ax = axes[0]
    (x1p, x1u, eep, eeu) = sample
    for i in range(min(5, x1p.shape[0])):
        ax.plot(t, x1p[i], color="tab:blue", lw=0.8, alpha=0.8)
        ax.plot(t, eep[i], color="k", lw=0.8, alpha=0.8)
    ax.plot(t, x1u.mean(0), color="tab:blue", ls="--", lw=1, label="$X_1$ (unperturbed mean)")
    ax.plot(t, eeu.mean(0), color="k", ls="--", lw=1, label="end effector (unperturbed mean)")
    ax.axvline(KICK_TIME, color="r", ls=":")
    ax.set_xlim(KICK_TIME - 0.5, KICK_TIME + 1.0), ax.set_xlabel("time (s)"), ax.set_ylabel("m")
    ax.set_title(f"d: kick at {KICK_TIME} s ({KICK_FREQ:g} Hz); peak RMS deviation "
                 f"X1 {dev1 * 100:.1f} cm, EE {deve * 100:.1f} cm", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1]
    shown = (np.asarray(phase) + 90.0) % 360.0 - 90.0        # −90..270°: 0° and 180° both interior
    ax.errorbar(freqs, shown, yerr=sd, fmt="ko-", ms=3, capsize=2, label="trials (Fig. 6e method)")
    ax.plot(freqs, (np.asarray(mean_phase) + 90.0) % 360.0 - 90.0, "--", color="tab:red", lw=1,
            label="mean path (Fourier phase)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("frequency (Hz)"), ax.set_ylabel("relative phase of $X_1$ vs $X_1 + X_2$ (deg)")
    ax.set_ylim(-90, 270), ax.set_yticks([-90, 0, 90, 180, 270])
    for v in (0, 180):
        ax.axhline(v, color="0.7", lw=0.5)
    ax.set_title("e: relative phase (circular mean ± circular s.d.); right axis: the mean\n"
                 "peak-to-peak amplitudes (the phase of a joint that hardly moves is ill-defined)", fontsize=9)
    amp = ax.twinx()   # the phase of a joint that hardly moves is ill-defined: show how much it moves
    amp.semilogy(freqs, 1e3 * np.asarray(amp_x1), "s-", color="tab:blue", ms=2.5, lw=0.8, alpha=0.6, label="$X_1$")
    amp.semilogy(freqs, 1e3 * np.asarray(amp_ee), "^-", color="0.5", ms=2.5, lw=0.8, alpha=0.6, label="end effector")
    amp.set_ylabel("mean peak-to-peak amplitude (mm)"), amp.legend(fontsize=7, loc="center right")
    fig.suptitle("Sim 9 (Fig. 6d, e): sinusoid tracking, M = 2", y=1.02)
    ctx.save_figure(fig, "sim9")


def _fig_sim10(ctx, marks, cost, cost_opt, obs, resh, obs_opt, resh_opt, half_at):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    axes[0].plot(marks, cost, "k-", label="best law so far (mean of the runs)")
    axes[0].axhline(cost_opt, color="r", ls="--", label="optimal law")
    axes[0].set_xlabel("evaluations"), axes[0].set_ylabel("cost of the best law so far"), axes[0].legend(fontsize=8)
    axes[1].plot(marks, 1e4 * obs, "k-", label="observed")
    axes[1].plot(marks, 1e4 * resh, "--", color="0.5", label="reshuffled")
    axes[1].axhline(1e4 * obs_opt, color="r", lw=1, label="optimal law: observed")
    axes[1].axhline(1e4 * resh_opt, color="r", lw=1, ls="--", label="optimal law: reshuffled")
    if half_at is not None:
        for ax in axes:
            ax.axvline(half_at, color="tab:blue", ls=":", lw=1,
                       label="gap reaches half the optimal law's" if ax is axes[1] else None)
    axes[1].set_xlabel("evaluations"), axes[1].set_ylabel("end-effector variance (cm²)"), axes[1].legend(fontsize=8)
    fig.suptitle("Sim 10 (Fig. 6f left): learning a postural feedback law by Nelder–Mead")
    ctx.save_figure(fig, "sim10")


# --- reproductions ------------------------------------------------------------------------
@reproduction("todorov2002-sim7", title="Telescopic pole, four targets: frozen X2 and synergies (Sim 7, Fig. 6a–b)",
              source="Todorov & Jordan 2002, Fig. 6a–b, main text; Suppl. §2–3, Suppl. Fig. 1", trials=1000,
              plants=("linear", "mujoco"))
def sim7(ctx):
    metrics, st, lqgs = {}, {}, {}
    for M in SIM7_M:
        reach = pole(M)
        pol = reach.policy
        rng = ctx.rng(M)
        if ctx.plant == "mujoco":
            x = run_closed_loop(reach.lqg, reach.model, pol, ctx.trials, rng).x
        else:
            x = simulate(pol, ctx.trials, rng).x
        E = level_rows(reach.lqg, M)
        lqgs[M] = reach.lqg
        st[M] = joint_stats(x, E)
        st[M]["rank"] = synergy_rank(pol.L)
        st[M]["policy"] = pol
        if M == 10:
            st[M]["syn"] = synergies(pol.L, st[M]["rank"])
    s3 = st[3]
    for k in range(3):
        metrics[f"x{k + 1}_mean_range_M3"] = float(np.ptp(s3["jnt_mean"][:, k]))
        metrics[f"x{k + 1}_sd_M3"] = float(s3["jnt_sd"][1:, k].mean())
    metrics["ee_mean_range_M3"] = float(np.ptp(s3["ee_mean"]))
    metrics["ee_sd_M3"] = float(s3["ee_sd"][1:].mean())
    # where the mean end effector passes the targets: the effort cost shrinks each excursion
    # toward the start (the printed weights; reported, not claimed)
    ee_at = s3["ee_mean"][target_steps()]
    metrics["ee_mean_at_targets_M3"] = [float(v) for v in ee_at]
    metrics["ee_target_miss_M3"] = [float(v) for v in ee_at - (0.3 * 3 + np.array(TARGET_OFFSETS))]
    metrics["rank_over_time_M10"] = [int(v) for v in st[10]["rank"]]
    metrics["rank_over_time_M3"] = [int(v) for v in st[3]["rank"]]
    metrics["rank_tolerance"] = f"{RANK_RTOL:g} x largest singular value of L over the movement"
    s = np.linalg.svd(st[10]["policy"].L, compute_uv=False)
    nz = s[s > RANK_RTOL * s.max()]
    metrics["singular_value_gap_M10"] = [float(nz.min() / s.max()), float(s[s <= RANK_RTOL * s.max()].max() / s.max())]
    metrics["control_dims_M10"] = int(st[10]["policy"].L.shape[1])
    metrics["state_dims_M10"] = int(st[10]["policy"].L.shape[2])
    metrics["expected_cost_M3"] = float(st[3]["policy"].expected_cost)
    metrics["expected_cost_M10"] = float(st[10]["policy"].expected_cost)
    # exact s.d. (linear model = MuJoCo plant) for reference
    mo = moments(st[3]["policy"])
    E3 = level_rows(lqgs[3], 3)
    ex = np.sqrt(np.einsum("ki,tij,kj->tk", E3["Jnt"], mo.x_cov, E3["Jnt"]))
    metrics["exact_x_sd_M3"] = [float(v) for v in ex[1:].mean(0)]
    metrics["exact_x_mean_range_M3"] = [float(v) for v in np.ptp(mo.x_mean @ E3["Jnt"].T, axis=0)]
    _fig_sim7(ctx, s3, st[10]["rank"], st[10]["syn"], ctx.plant)

    r1, r3 = metrics["x1_mean_range_M3"], metrics["x3_mean_range_M3"]
    r2 = metrics["x2_mean_range_M3"]
    sd1, sd2, sd3, sde = (metrics[k] for k in ("x1_sd_M3", "x2_sd_M3", "x3_sd_M3", "ee_sd_M3"))
    rank = st[10]["rank"]
    ok, drops = drops_follow_targets(rank, target_steps())
    claims = [
        Claim("M = 3: the mean of X2 is nearly constant (range < 10 % of X1's and X3's)",
              r2 < 0.1 * min(r1, r3), f"mean ranges X1 {r1 * 100:.2f}, X2 {r2 * 100:.3f}, X3 {r3 * 100:.2f} cm"),
        Claim("M = 3: X2 fluctuates as much as X1 and X3 (s.d. within 25 % of their mean s.d.)",
              sd2 >= 0.75 * (sd1 + sd3) / 2,
              f"s.d. X1 {sd1 * 100:.2f}, X2 {sd2 * 100:.2f}, X3 {sd3 * 100:.2f} cm; ratio {2 * sd2 / (sd1 + sd3):.2f}"),
        Claim("M = 3: X2 fluctuates more than the end effector", sd2 > sde,
              f"s.d. X2 {sd2 * 100:.2f} > end effector {sde * 100:.2f} cm"),
        Claim("M = 10: at most 4 of the 19 control dimensions are used at any time",
              int(rank.max()) <= 4, f"max rank {int(rank.max())} of {metrics['control_dims_M10']}"),
        Claim("M = 10: one synergy fewer after each target", ok,
              f"rank drops at control steps {drops} (targets at steps {target_steps()}); "
              f"ranks in the four segments {[int(rank[s - 12]) for s in target_steps()]}"),
    ]
    return metrics, claims


@reproduction("todorov2002-sim8", title="Controlled parameters and complexity: five indices, cost ratio vs M (Sim 8, Fig. 6c, 6f)",
              source="Todorov & Jordan 2002, Fig. 6c, 6f (right), main text; Suppl. §3", trials=2000)
def sim8(ctx):
    metrics = {}
    pols, dev, prob, E, reach = five_indices(SIM8_M, matched=True)
    mo_opt = moments(pols["Tar"])
    raw = np.array([level_variability(pols[k], prob, E) for k in LEVELS])
    scale = caption_scale(pols["Tar"], E, mo_opt.u_mean)
    var_cm = raw * scale[None]
    metrics["levels"] = list(LEVELS)
    metrics["variability_by_index"] = var_cm.tolist()
    metrics["variability_by_index_raw"] = raw.tolist()
    metrics["variability_units"] = "cm; Cntl and Frc converted as in the Fig. 6c caption (raw: N, N, m, m, m)"
    metrics["caption_scale"] = scale.tolist()
    metrics["mean_deviation_own_level_matched"] = dev
    mc = np.array([level_variability_mc(pols[k], prob, E, ctx.trials, ctx.rng(i)) for i, k in enumerate(LEVELS)])
    metrics["variability_by_index_mc"] = (mc * scale[None]).tolist()
    lit, dev_lit, *_ = five_indices(SIM8_M, matched=False)
    raw_lit = np.array([level_variability(lit[k], prob, E) for k in LEVELS])
    metrics["variability_by_index_unmatched"] = (raw_lit * scale[None]).tolist()
    metrics["mean_deviation_own_level_unmatched"] = dev_lit

    Ms = SWEEP_M_QUICK if ctx.quick else SWEEP_M
    sweep = run_map(_sweep_point, list(Ms), label="sim8 M", processes=_processes(ctx))
    metrics["M_values"] = [s["M"] for s in sweep]
    metrics["cost_ratio_vs_M"] = [s["cost_optimal"] / s["cost_tracking"] for s in sweep]
    metrics["cost_ratio_vs_M_matched"] = [s["cost_optimal"] / s["cost_tracking_matched"] for s in sweep]
    metrics["cost_optimal_vs_M"] = [s["cost_optimal"] for s in sweep]
    metrics["cost_tracking_vs_M"] = [s["cost_tracking"] for s in sweep]
    metrics["tracking_mean_deviation_vs_M"] = [s["tracking_mean_dev"] for s in sweep]
    metrics["observed_ee_var_vs_M"] = [s["observed"] for s in sweep]
    metrics["reshuffled_ee_var_vs_M"] = [s["reshuffled"] for s in sweep]
    metrics["cost_compared"] = ("the task's expected total cost (task error + effort, exact moments) of each "
                                "controller; tracking targets = the mean joint lengths (literal)")
    _fig_sim8(ctx, var_cm, sweep)

    own = [int(np.argmin(var_cm[:, j])) for j in range(5)]
    ratio, ratio_m = np.array(metrics["cost_ratio_vs_M"]), np.array(metrics["cost_ratio_vs_M_matched"])
    obs, resh = np.array(metrics["observed_ee_var_vs_M"]), np.array(metrics["reshuffled_ee_var_vs_M"])
    Mv = np.array(metrics["M_values"])
    gap = resh - obs
    rho, rho_m, rho_gap = _spearman(Mv, ratio), _spearman(Mv, ratio_m), _spearman(Mv[Mv > 1], gap[Mv > 1])
    lit_own = [int(np.argmin(raw_lit[:, j])) for j in range(5)]
    claims = [
        Claim("M = 2: each level's variability is lowest when the index of performance is on that level",
              own == list(range(5)),
              f"argmin index per level {[LEVELS[i] for i in own]} (means matched; with literal targets "
              f"{[LEVELS[i] for i in lit_own]})"),
        Claim("cost ratio (optimal / joint tracking) < 1 and falling with M (Spearman < −0.9)",
              bool(np.all(ratio < 1) and rho < -0.9),
              f"{ratio[0]:.2f} at M = {Mv[0]} to {ratio[-1]:.2f} at M = {Mv[-1]}, rho {rho:+.2f} (paper 0.9 to "
              f"0.22); with matched means {ratio_m[0]:.3f} to {ratio_m[-1]:.3f}, rho {rho_m:+.2f}"),
        Claim("observed < reshuffled end-effector variance for M > 1, the gap growing with M (Spearman > 0.9)",
              bool(np.all(obs[Mv > 1] < resh[Mv > 1]) and rho_gap > 0.9),
              f"gap {gap[Mv > 1][0] * 1e4:.3f} cm² at M = {Mv[Mv > 1][0]} to {gap[-1] * 1e4:.3f} cm² at M = {Mv[-1]}, "
              f"rho {rho_gap:+.2f}"),
    ]
    return metrics, claims


@reproduction("todorov2002-sim9", title="Sinusoid tracking: perturbations and phase modes (Sim 9, Fig. 6d–e)",
              source="Todorov & Jordan 2002, Fig. 6d–e, main text; Suppl. §3", trials=100)
def sim9(ctx):
    freqs = FREQS_QUICK if ctx.quick else FREQS
    jobs = [(float(f), ctx.trials, [ctx.seed, 9, i]) for i, f in enumerate(freqs)]
    pts = run_map(_phase_point, jobs, label="sim9 freq", processes=_processes(ctx))
    metrics = {"freqs_hz": [p["freq"] for p in pts], "relative_phase_deg": [p["phase"] for p in pts],
               "phase_sd_deg": [p["sd"] for p in pts], "n_minima": [p["n"] for p in pts],
               "mean_amplitude_x1_m": [p["amp_x1"] for p in pts], "mean_amplitude_ee_m": [p["amp_ee"] for p in pts],
               "mean_path_phase_deg": [p["mean_phase"] for p in pts]}
    # perturbation test
    pol, reach = sinusoid_policy(KICK_FREQ)
    E = level_rows(reach.lqg, 2)
    step = int(round(KICK_TIME / DT))
    kicks = np.zeros((ctx.trials, pol.N - 1, pol.problem.m))
    scale = force_kick_on_ctrl(reach.lqg)
    kicks[:, step] = ctx.rng(1).standard_normal((ctx.trials, pol.problem.m)) * KICK_FORCE_SD * scale
    xu = simulate_kicked(pol, ctx.trials, ctx.rng(2), np.zeros_like(kicks))
    xp = simulate_kicked(pol, ctx.trials, ctx.rng(2), kicks)
    d1 = (xp - xu) @ E["Jnt"][0]
    de = (xp - xu) @ E["Trj"][0]
    win = slice(step + 1, step + 1 + int(round(KICK_WINDOW / DT)))
    rms1, rmse = np.sqrt((d1 ** 2).mean(0)), np.sqrt((de ** 2).mean(0))
    metrics["perturbation_dev_intermediate_m"] = float(rms1[win].max())
    metrics["perturbation_dev_end_effector_m"] = float(rmse[win].max())
    metrics["perturbation_dev_end_effector_after_window_m"] = float(rmse[win.stop])
    metrics["perturbation_ctrl_sd_N"] = KICK_FORCE_SD * scale
    t = np.arange(pol.N) * DT
    sample = (xp[:5] @ E["Jnt"][0], xu @ E["Jnt"][0], xp[:5] @ E["Trj"][0], xu @ E["Trj"][0])
    _fig_sim9(ctx, t, metrics["perturbation_dev_intermediate_m"], metrics["perturbation_dev_end_effector_m"],
              sample, metrics["freqs_hz"], metrics["relative_phase_deg"], metrics["phase_sd_deg"],
              metrics["mean_amplitude_x1_m"], metrics["mean_amplitude_ee_m"], metrics["mean_path_phase_deg"])

    f = np.array(metrics["freqs_hz"])
    ph, sd = np.abs(np.array(metrics["relative_phase_deg"])), np.array(metrics["phase_sd_deg"])
    low, high = f <= f[0] + 0.2 * (f[-1] - f[0]) + 1e-9, f >= f[-1] - 0.2 * (f[-1] - f[0]) - 1e-9
    below = np.flatnonzero(np.cumprod(ph < 45))                 # leading run of |phase| < 45°
    above = np.flatnonzero(np.cumprod((ph > 135)[::-1]))        # trailing run of |phase| > 135°
    f_lo = f[below[-1]] if len(below) else np.nan
    f_hi = f[::-1][above[-1]] if len(above) else np.nan
    sharp = bool(np.isfinite(f_lo) and np.isfinite(f_hi) and 0 < f_hi - f_lo <= 0.5 + 1e-9)
    jmax = int(np.argmax(sd))
    fluct = bool(sharp and f_lo - 0.3 - 1e-9 <= f[jmax] <= f_hi + 0.3 + 1e-9
                 and sd[jmax] >= 1.5 * max(sd[low].mean(), sd[high].mean()))
    metrics["transition_hz"] = [float(f_lo), float(f_hi)]
    d1m, dem = metrics["perturbation_dev_intermediate_m"], metrics["perturbation_dev_end_effector_m"]
    claims = [
        Claim("after the perturbation the intermediate point deviates more than the end effector", d1m > dem,
              f"peak RMS deviation X1 {d1m * 100:.2f} cm vs end effector {dem * 100:.2f} cm (ratio {d1m / dem:.1f})"),
        Claim("relative phase near 0° at low and near 180° at high frequencies (|phase| < 30° in the lowest "
              "fifth, > 150° in the highest)", bool(np.all(ph[low] < 30) and np.all(ph[high] > 150)),
              f"|phase| {ph[low].max():.0f}° max at {f[low].min():g}–{f[low].max():g} Hz, "
              f"{ph[high].min():.0f}° min at {f[high].min():g}–{f[high].max():g} Hz"),
        Claim("sharp transition: from |phase| < 45° to > 135° within 0.5 Hz", sharp,
              f"last in-phase {f_lo:g} Hz, first anti-phase {f_hi:g} Hz"),
        Claim("larger phase fluctuations in the transition (max circular s.d. within 0.3 Hz of it, ≥ 1.5× "
              "either end's mean)", fluct,
              f"max s.d. {sd[jmax]:.0f}° at {f[jmax]:g} Hz; low-end mean {sd[low].mean():.0f}°, "
              f"high-end mean {sd[high].mean():.0f}°"),
    ]
    return metrics, claims


@reproduction("todorov2002-sim10", title="Learning a postural feedback law: redundancy used before the optimum (Sim 10, Fig. 6f left)",
              source="Todorov & Jordan 2002, Fig. 6f (left), main text; Suppl. §3", trials=100)
def sim10(ctx):
    runs, evals = (RUNS_QUICK, EVALUATIONS_QUICK) if ctx.quick else (RUNS, EVALUATIONS)
    jobs = [(evals, ctx.trials, [ctx.seed, 10, i]) for i in range(runs)]
    out = run_map(_learning_run, jobs, label="sim10 run", processes=_processes(ctx))
    n = min(len(o["marks"]) for o in out)
    avg = lambda key: np.mean([o[key][:n] for o in out], axis=0)
    mean = lambda key: float(np.mean([o[key] for o in out]))
    marks = out[0]["marks"][:n]
    metrics = {
        "runs": runs, "evaluations": int(min(o["evaluations"] for o in out)),
        "cost_initial": mean("cost_initial"), "cost_final": mean("cost_final"), "cost_optimal": mean("cost_optimal"),
        "cost_final_by_run": [o["cost_final"] for o in out],
        "observed_ee_var_initial": mean("observed_initial"), "reshuffled_ee_var_initial": mean("reshuffled_initial"),
        "observed_ee_var_optimal": mean("observed_optimal"), "reshuffled_ee_var_optimal": mean("reshuffled_optimal"),
        "curve_evaluations": [int(v) for v in marks],
        "cost_curve": avg("cost").tolist(), "observed_ee_var_curve": avg("observed").tolist(),
        "reshuffled_ee_var_curve": avg("reshuffled").tolist(),
        "optimal_law_stationarity": out[0]["stationarity"],
    }
    c0, cf, co = metrics["cost_initial"], metrics["cost_final"], metrics["cost_optimal"]
    cost = np.array(metrics["cost_curve"])
    gap = np.array(metrics["reshuffled_ee_var_curve"]) - np.array(metrics["observed_ee_var_curve"])
    gap_opt = metrics["reshuffled_ee_var_optimal"] - metrics["observed_ee_var_optimal"]
    gap0 = metrics["reshuffled_ee_var_initial"] - metrics["observed_ee_var_initial"]
    reached = np.flatnonzero(gap >= 0.5 * gap_opt)
    if len(reached):
        j = int(reached[0])
        excess = (cost[j] - co) / (c0 - co)
        where = f"gap reaches half the optimal law's after {int(marks[j])} evaluations, cost excess still {excess:.0%}"
    else:
        where = "the gap never reaches half the optimal law's"
    metrics["evaluations_to_half_optimal_gap"] = int(marks[reached[0]]) if len(reached) else None
    obs_c, resh_c = np.array(metrics["observed_ee_var_curve"]), np.array(metrics["reshuffled_ee_var_curve"])
    excess_c = (cost - co) / (c0 - co)
    ratio = resh_c / obs_c
    ratio_opt = metrics["reshuffled_ee_var_optimal"] / metrics["observed_ee_var_optimal"]
    metrics["reshuffled_over_observed_curve"] = ratio.tolist()
    metrics["reshuffled_over_observed_optimal"] = float(ratio_opt)
    _fig_sim10(ctx, marks, cost, co, np.array(metrics["observed_ee_var_curve"]),
               np.array(metrics["reshuffled_ee_var_curve"]), metrics["observed_ee_var_optimal"],
               metrics["reshuffled_ee_var_optimal"], metrics["evaluations_to_half_optimal_gap"])
    claims = [
        Claim("learning lowers the cost of the feedback law (every run)",
              bool(cf < c0 and all(o["cost_final"] < o["cost_initial"] for o in out)),
              f"{c0:.6f} → {cf:.6f} (optimal law {co:.6f}); {(c0 - cf) / (c0 - co):.0%} of the way"),
        Claim("redundancy is exploited long before the optimal law is reached: observed < reshuffled "
              "end-effector variance at every evaluation with ≥ 10 % of the cost excess left, and "
              f"reshuffled/observed grows during learning (final ≥ {RATIO_GROWTH:g} × initial)",
              bool(np.all(obs_c[excess_c >= 0.1] < resh_c[excess_c >= 0.1])
                   and ratio[-1] >= RATIO_GROWTH * ratio[0] and excess_c[-1] >= 0.1),
              f"reshuffled/observed {ratio[0]:.2f} → {ratio[-1]:.2f} (optimal law {ratio_opt:.1f}) with "
              f"{excess_c[-1]:.0%} of the cost excess left; {where}; gap initial {gap0 * 1e4:.3f}, "
              f"final {gap[-1] * 1e4:.3f}, optimal {gap_opt * 1e4:.3f} cm²"),
    ]
    return metrics, claims
