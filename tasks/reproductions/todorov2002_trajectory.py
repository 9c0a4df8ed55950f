"""Todorov & Jordan 2002, Sims 3–6 (Figs. 3, 4): trajectory redundancy.

Common parameters (Suppl. §2–3, as in :mod:`.todorov2002`): Δt = 10 ms; a 1-kg 2-D point mass,
second-order muscles τ1 = τ2 = 40 ms as two printed first-order filters in series (the library's
:func:`mjofc.models.linear.tj_point_masses`, used as is); 4 steps of extra sensory delay (50 ms
in all); σs = σu = 0.4 with the circular motor noise of Suppl. §2; effort r = 0.002, R = r/N·I;
stopping weights w_v = 0.1, w_f = 0.01; task-error scale 1/(P + 2) for P positional
constraints. Targets are numbers times a constant-1 state (the tracking form of Suppl. §2; with
known targets it is the same cost as target states).

Time: the paper's time index t = 1..T is in units of 10 ms (Suppl. §1), so the 0-based index
k of a state is at (k + 1)·10 ms and a movement of D ms has N = D/10 time points (Sim 1: 50
points for 500 ms, as in :mod:`.todorov2002`); :func:`step_of` and :func:`ms_of` convert.

Choices where the paper gives a figure but not its numbers (the constants below):

* Sim 3 layout (Fig. 3a inset): five widely spaced targets in a zig-zag, start (0, 0), then
  (10, 10), (20, 0), (30, 10), end (40, 0) cm: four 14-cm segments, 57 cm in 1,520 ms.
  Condition B: 16 extra targets, 4 per segment at 1/5..4/5 of the arc length of A's mean path
  between consecutive targets (Fig. 3a shows the gray targets spread along the path).
* Sim 4 layout (Fig. 3b): start (0, 0), targets (10, 10), (20, 0), end (30, 10) cm; the three
  times 550/950/1,400 ms are read as the two intermediate targets and the end (experiment 3's
  1.2–1.4 s time window; "the first or the second intermediate target" is small). "The spatial
  error at the smaller target was scaled by a factor of 2": its error rows are doubled (its
  quadratic cost × 4). A third condition with both targets large is the reference for "more
  variance at the remaining target".
* Conditions that are compared (A and B; the Sim 4 conditions) run on common random numbers:
  the same seed and the same state, sensor and control sizes give the same noise draws.
* Positional variance along the path (Methods): :func:`mjofc.tasks.analysis.trajectory.path_variance`
  (100 points, nearest point on each trial's resampled path, 5 % trimmed at each end), in cm².
  "At the targets": at the mean-path point nearest each intermediate target; "between the
  targets": at the arc-length midpoints between consecutive intermediate targets (the paper's
  "midpoints between those targets"). Modulation index: Suppl. §5, (max − min) / mean over the
  middle 60 % of the path.
* Sim 6 tracking targets: Sim 5's mean positions at 10 times equally spaced over the movement,
  90, 180, …, 900 ms (the last is the end), weight 1/(P + 2) = 1/12 as printed, no stopping.
  Fig. 4b's "tracking brings the end variance to almost zero" does not hold at that weight
  (end/peak 0.16); :func:`tracking_weight_sweep` reports it at 0.1–10 × the weight (0.04 at
  0.1–0.3 ×, with the ball 36–43 cm off instead of 29) and the figure draws it.
* Fig. 4b on the model: a 500-ms window, 400–900 ms (the paper's "500-ms time window" around
  peak velocity; peak velocity is near release at 750 ms and the movement ends at 900 ms);
  variance = det of the 2×2 position covariance (exact moments), normalized to its peak in the
  window; correlation of the end-point coordinates with x(t), y(t), averaged over x and y
  (exact lagged covariances, checked against the Monte Carlo trials).
"""

from __future__ import annotations

import numpy as np

from ...controllers.costs import CostBuilder, position_error, stop_error
from ...controllers.delay import augment_delay
from ...controllers.linear_sim import moments, simulate
from ...controllers.lqg import make_problem, solve_finite_horizon
from ...models.linear import tj_point_masses
from ..analysis.trajectory import modulation_index, nearest_index, path_variance
from ..outputs.executor import run_map
from . import Claim, reproduction
from .todorov2002 import DELAY_STEPS, DT, EFFORT_R, SIGMA_S, SIGMA_U

# --- parameters ----------------------------------------------------------------------------
MUSCLE_TAU = (0.04, 0.04)                                    # s, τ1 = τ2 (Suppl. §2)
# Sim 3 (Suppl. §3; layout chosen, see the module docstring)
SIM3_START = (0.0, 0.0)                                      # m
SIM3_TARGETS = ((0.10, 0.10), (0.20, 0.0), (0.30, 0.10), (0.40, 0.0))  # 3 via points + end, m
SIM3_DURATION_MS = 1520                                      # condition A, as observed
PAPER_PASSAGE_MS = (460, 750, 1050)                          # the paper's optimized times
DATA_PASSAGE_MS = (400, 720, 1040)                           # measured (Suppl. §3)
EXTRA_PER_SEGMENT = 4                                        # 4 segments × 4 = 16 extra targets
SEARCH_STEPS = (12, 4, 1)                                    # compass-search step sizes (10-ms steps)
# solver tolerance inside the search: the expected cost then agrees with the 1e-12 solution to
# ~1e-12 relative, far below the cost differences of ±1-step neighbours near the optimum (~1e-4)
SEARCH_RTOL = 1e-7
# Sim 4 (Suppl. §3; layout chosen)
SIM4_START = (0.0, 0.0)
SIM4_TARGETS = ((0.10, 0.10), (0.20, 0.0), (0.30, 0.10))     # 2 via points + end, m
SIM4_PASSAGE_MS = (550, 950, 1400)
SMALL_ERROR_SCALE = 2.0                                      # error × 2 at the small target
SIM4_CONDITIONS = {"1 small": 0, "2 small": 1}               # condition -> small via point
# Sims 5–6 (Suppl. §3)
HAND_START = (1.0, 0.3)                                      # m, mean
HAND_START_SD = 0.04                                         # m, circular Gaussian
RELEASE_MS, STOP_MS = 750, 900
RELEASE_AT = (0.7, 0.0)                                      # m, release region
FLIGHT_S = 0.5                                               # s at constant velocity
BALL_TARGET = (2.2, 0.0)                                     # m
TRACK_POINTS = 10
# Sim 6 sensitivity (reported, not a claim): the tracking weight times these factors
TRACK_WEIGHT_SCALES = (0.1, 0.3, 1.0, 3.0, 10.0)
FIG4_WINDOW_MS = (400, 900)
DATA_END_RELEASE_RATIO = 7.6                                 # experiment 4 (main text)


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


def _problem(plant, Q, start, *, start_sd=0.0):
    """Initial state (start position, constant 1, s.d. ``start_sd`` on the positions), effort
    R = r/N·I, and the 4-step extra sensory delay."""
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
    return _problem(plant, cb.Q, start), plant


def solve(problem, rtol=1e-12):
    """The optimal policy of ``problem``."""
    return solve_finite_horizon(problem.A, problem.B, problem.H, problem.Q, problem.R,
                                problem.x1, problem.S1, C=problem.C,
                                sensor_cov=problem.sensor_cov, rtol=rtol, max_iter=5000)


# --- Sim 3: passage times by minimizing the exact expected cost ----------------------------
def _via_cost(args) -> float:
    """Expected cost of the via-point task at given passage steps (module level: picklable)."""
    start, targets, steps, N = args
    problem, _ = via_point_task(start, targets, steps, N)
    return solve(problem, rtol=SEARCH_RTOL).expected_cost


def optimize_passage_times(start, targets, N, init, *, steps=SEARCH_STEPS, processes=None):
    """Intermediate passage steps minimizing the exact expected cost (the end stays at N-1).

    Compass search on the integer time steps: at step size h, all single-coordinate moves ±h
    that keep the times ordered inside (0, N-1) are evaluated (in parallel with
    :func:`~mjofc.tasks.outputs.executor.run_map`); the best is taken while it lowers the cost, then
    the next (smaller) h; the last h is 1, so it stops where no ±1 move improves. The solver's
    ``expected_cost`` is exact, so the search sees no sampling noise.

    Returns (steps tuple, cost, number of cost evaluations).
    """
    cache: dict[tuple, float] = {}

    def evaluate(points):
        new = [p for p in dict.fromkeys(points) if p not in cache]
        costs = run_map(_via_cost, [(start, targets, p + (N - 1,), N) for p in new],
                        processes=processes, label="passage times")
        cache.update(zip(new, costs))
        return [cache[p] for p in points]

    cur = tuple(int(s) for s in init)
    best = evaluate([cur])[0]
    for h in steps:
        while True:
            cands = []
            for i in range(len(cur)):
                for d in (-h, h):
                    c = list(cur)
                    c[i] += d
                    if all(a < b for a, b in zip([0] + c, c + [N - 1])):
                        cands.append(tuple(c))
            if not cands:
                break
            costs = evaluate(cands)
            j = int(np.argmin(costs))
            if costs[j] >= best:
                break
            cur, best = cands[j], costs[j]
    return cur, best, len(cache)


def extra_targets(mean_pos, steps, start_step=0, per_segment=EXTRA_PER_SEGMENT):
    """Condition B's extra targets on A's mean path (N, 2): ``per_segment`` per segment between
    consecutive targets (passed at ``steps``), equally spaced in arc length, and their passage
    steps: where A's mean path passes nearest (Suppl. §3)."""
    seg = np.linalg.norm(np.diff(mean_pos, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    bounds = [start_step] + list(steps)
    pts = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        for f in np.arange(1, per_segment + 1) / (per_segment + 1):
            q = s[a] + f * (s[b] - s[a])
            pts.append([np.interp(q, s, mean_pos[:, 0]), np.interp(q, s, mean_pos[:, 1])])
    pts = np.array(pts)
    return pts, [nearest_index(mean_pos, p) for p in pts]


def merge_targets(targets, steps, extra, extra_steps):
    """All targets and passage steps in time order (a shared passage time is refused)."""
    T = np.vstack([targets, extra])
    k = np.concatenate([steps, extra_steps]).astype(int)
    if len(set(k.tolist())) != len(k):
        raise ValueError("two targets share a passage time; use fewer extra targets")
    order = np.argsort(k)
    return T[order], [int(v) for v in k[order]]


def target_variances(pv, via_cm):
    """Along-path variance at the via points (cm, (J, 2)) and at the arc-length midpoints
    between consecutive via points: (at (J,), between (J-1,), at indices, midpoint indices)."""
    at_idx = [pv.at(p) for p in via_cm]
    mid_idx = [pv.at_fraction((pv.s[a] + pv.s[b]) / 2) for a, b in zip(at_idx[:-1], at_idx[1:])]
    return pv.var[at_idx], pv.var[mid_idx], at_idx, mid_idx


def run_condition(problem, plant, trials, rng, via_m):
    """Solve, simulate ``trials`` and measure the variance along the path at the via points."""
    policy = solve(problem)
    tr = simulate(policy, trials, rng)
    pos_cm = tr.x[:, :, plant.index["pos"]] * 100
    pv = path_variance(pos_cm)
    at, between, ai, mi = target_variances(pv, np.asarray(via_m) * 100)
    return dict(policy=policy, pos_cm=pos_cm, pv=pv, at=at, between=between, at_idx=ai, mid_idx=mi)


def sim3_model(trials, rngs, *, processes=None):
    """Condition A (passage times optimized) and B (16 extra targets on A's mean path, same
    timing), simulated with ``rngs[0]`` and ``rngs[1]`` (pass generators with the same seed to
    compare the conditions on common random numbers). Returns (metrics, A, B, extra targets
    (16, 2) m)."""
    N = step_of(SIM3_DURATION_MS) + 1
    targets = np.asarray(SIM3_TARGETS)
    # neutral start for the search: the movement time split equally among the four segments
    init = tuple(int(round(j * (N - 1) / len(targets))) for j in range(1, len(targets)))
    steps, cost, n_eval = optimize_passage_times(SIM3_START, targets, N, init, processes=processes)
    steps_A = list(steps) + [N - 1]
    paper_steps = tuple(step_of(t) for t in PAPER_PASSAGE_MS) + (N - 1,)
    cost_paper = _via_cost((SIM3_START, targets, paper_steps, N))

    probA, plant = via_point_task(SIM3_START, targets, steps_A, N)
    A = run_condition(probA, plant, trials, rngs[0], targets[:-1])
    meanA = A["policy"].x_mean[:, plant.index["pos"]]
    extra, extra_steps = extra_targets(meanA, steps_A)
    targets_B, steps_B = merge_targets(targets, steps_A, extra, extra_steps)
    probB, _ = via_point_task(SIM3_START, targets_B, steps_B, N)
    B = run_condition(probB, plant, trials, rngs[1], targets[:-1])

    passage_ms = [float(v) for v in ms_of(steps)]
    metrics = {
        "passage_times_ms": passage_ms,
        "paper_passage_times_ms": list(PAPER_PASSAGE_MS),
        "passage_time_diff_ms": [p - q for p, q in zip(passage_ms, PAPER_PASSAGE_MS)],
        "data_passage_times_ms": list(DATA_PASSAGE_MS),
        "expected_cost_A": cost,
        "expected_cost_at_paper_times_rel": cost_paper / cost - 1,  # how flat the optimum is
        "search_evaluations": n_eval,
        "via_point_miss_cm_A": np.linalg.norm(meanA[steps_A] - targets, axis=1) * 100,
        "var_at_targets_A": float(A["at"].mean()),
        "var_between_targets_A": float(A["between"].mean()),
        "var_at_targets_B": float(B["at"].mean()),
        "var_between_targets_B": float(B["between"].mean()),
        "var_at_each_target_A": A["at"], "var_between_each_A": A["between"],
        "var_at_each_target_B": B["at"], "var_between_each_B": B["between"],
        "var_mean_A": float(A["pv"].var[A["pv"].keep].mean()),
        "var_mean_B": float(B["pv"].var[B["pv"].keep].mean()),
        "modulation_index_A": modulation_index(A["pv"]),
        "modulation_index_B": modulation_index(B["pv"]),
        "passage_times_B_ms": [float(v) for v in ms_of(steps_B)],
    }
    return metrics, A, B, extra


def sim3_claims(m) -> list[Claim]:
    vA, bA, vB, bB = (m[k] for k in ("var_at_targets_A", "var_between_targets_A",
                                      "var_at_targets_B", "var_between_targets_B"))
    mA, mB = m["modulation_index_A"], m["modulation_index_B"]
    return [
        Claim("A: variance at the intermediate targets is smaller than between them",
              vA < bA, f"{vA:.3f} < {bA:.3f} cm² (data 0.14 vs 0.26)"),
        Claim("B is flatter than A (smaller modulation index, Suppl. §5)", mB < mA,
              f"{mB:.2f} < {mA:.2f} (experiment 2 data: 1.43 vs 2.10)"),
        Claim("compared with A, B's variance is larger at A's targets", vB > vA,
              f"B {vB:.3f} vs A {vA:.3f} cm² (data 0.18 vs 0.14)"),
        Claim("compared with A, B's variance is smaller between A's targets", bB < bA,
              f"B {bB:.3f} vs A {bA:.3f} cm² (data 0.18 vs 0.26)"),
    ]


# --- plots ---------------------------------------------------------------------------------
def _paths_panel(ax, cond, start, targets, title, extra=None, sizes=None, n_show=20):
    pos = cond["pos_cm"]
    for k in range(min(n_show, len(pos))):
        ax.plot(pos[k, :, 0], pos[k, :, 1], color="0.75", lw=0.5)
    ax.plot(*cond["pv"].mean.T, color="k", lw=2)
    if extra is not None:
        ax.plot(extra[:, 0] * 100, extra[:, 1] * 100, "o", mfc="0.6", mec="0.4", ms=5)
    t = np.asarray(targets) * 100
    ax.scatter(t[:, 0], t[:, 1], s=60 if sizes is None else sizes, c="k", zorder=3)
    ax.plot(start[0] * 100, start[1] * 100, "s", color="k", ms=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)"), ax.set_ylabel("y (cm)")
    ax.set_title(title, fontsize=9)


def _variance_panel(ax, cond, label, color):
    pv = cond["pv"]
    k = pv.keep
    ax.plot(pv.s[k] * 100, pv.var[k], color=color, lw=2, label=label)
    ax.plot(pv.s[cond["at_idx"]] * 100, pv.var[cond["at_idx"]], "o", color=color, ms=6)
    ax.set_xlabel("path length (%)"), ax.set_ylabel("positional variance (cm$^2$)")


def _sim3_figure(ctx, name, title, m, A, B, extra):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), gridspec_kw=dict(width_ratios=[1, 1, 1.2]))
    times = ", ".join(f"{t:.0f}" for t in m["passage_times_ms"])
    _paths_panel(axes[0], A, SIM3_START, SIM3_TARGETS,
                 f"A: passage {times} ms (paper {', '.join(map(str, PAPER_PASSAGE_MS))})")
    _paths_panel(axes[1], B, SIM3_START, SIM3_TARGETS, "B: 16 extra targets on A's mean path", extra=extra)
    _variance_panel(axes[2], A, f"A (modulation {m['modulation_index_A']:.2f})", "k")
    _variance_panel(axes[2], B, f"B (modulation {m['modulation_index_B']:.2f})", "tab:gray")
    axes[2].set_ylim(bottom=0)
    axes[2].legend(fontsize=8)
    axes[2].set_title(f"variance along the path ({ctx.trials} trials; dots: A's via points)", fontsize=9)
    fig.suptitle(title)
    ctx.save_figure(fig, name)


# --- reproductions -------------------------------------------------------------------------
@reproduction("todorov2002-sim3", title="Via points: variance between targets, flattened by extra targets (Sim 3, Fig. 3a)",
              source="Todorov & Jordan 2002, Fig. 3a, main text; Suppl. §2–3, §5", trials=1000)
def sim3(ctx):
    # A and B run on the same noise draws (common random numbers: the same seed, and the same
    # state, sensor and control sizes), so their difference is measured with less noise
    metrics, A, B, extra = sim3_model(ctx.trials, (ctx.rng(0), ctx.rng(0)))
    metrics["extra_targets_B_cm"] = (extra * 100).round(3)
    metrics.update({"path_fraction_A": A["pv"].s, "var_profile_A": A["pv"].var,
                    "path_fraction_B": B["pv"].s, "var_profile_B": B["pv"].var})
    claims = sim3_claims(metrics)
    _sim3_figure(ctx, "sim3", "Sim 3 (Fig. 3a): the optimal controller lets variance grow between the targets",
                 metrics, A, B, extra)
    return metrics, claims


def sim4_task(small: int | None):
    """Sim 4's problem with via point ``small`` (0 or 1; None: all equal) the small target."""
    N = step_of(SIM4_PASSAGE_MS[-1]) + 1
    scale = np.ones(len(SIM4_TARGETS))
    if small is not None:
        scale[small] = SMALL_ERROR_SCALE
    return via_point_task(SIM4_START, SIM4_TARGETS, [step_of(t) for t in SIM4_PASSAGE_MS], N,
                          error_scale=scale)


def _exact_var_at(policy, plant, steps):
    """Trace of the exact 2×2 position covariance (cm²) at time indices ``steps``."""
    cov = moments(policy).x_cov
    P = plant.index["pos"]
    return np.array([np.trace(cov[k][np.ix_(P, P)]) * 1e4 for k in steps])


def sim4_model(trials, rngs):
    """'1 small', '2 small' and (for reference) all targets equal, simulated with ``rngs``
    (one per condition; the same seed gives common random numbers). Returns (metrics,
    conditions)."""
    via = np.asarray(SIM4_TARGETS[:-1])
    via_steps = [step_of(t) for t in SIM4_PASSAGE_MS[:-1]]
    conds, exact = {}, {}
    for rng, (name, small) in zip(rngs, list(SIM4_CONDITIONS.items()) + [("equal", None)]):
        problem, plant = sim4_task(small)
        conds[name] = run_condition(problem, plant, trials, rng, via)
        exact[name] = _exact_var_at(conds[name]["policy"], plant, via_steps)
    small_v = [conds[c]["at"][j] for c, j in SIM4_CONDITIONS.items()]
    large_v = [conds[c]["at"][1 - j] for c, j in SIM4_CONDITIONS.items()]
    # the same (large) target when no target is small
    large_eq = [conds["equal"]["at"][1 - j] for j in SIM4_CONDITIONS.values()]
    metrics = {
        "var_small_target": float(np.mean(small_v)),
        "var_large_target": float(np.mean(large_v)),
        "var_small_target_by_condition": small_v, "var_large_target_by_condition": large_v,
        "var_large_targets_when_equal": float(np.mean(large_eq)),
        "var_at_targets_equal_sizes": conds["equal"]["at"],
        # exact trace of the position covariance at the passage time (includes timing variance)
        "var_small_target_exact": float(np.mean([exact[c][j] for c, j in SIM4_CONDITIONS.items()])),
        "var_large_target_exact": float(np.mean([exact[c][1 - j] for c, j in SIM4_CONDITIONS.items()])),
        "passage_times_ms": list(SIM4_PASSAGE_MS),
        "modulation_index_by_condition": {c: modulation_index(conds[c]["pv"]) for c in conds},
    }
    return metrics, conds


def sim4_claims(m) -> list[Claim]:
    s, l, e = m["var_small_target"], m["var_large_target"], m["var_large_targets_when_equal"]
    return [
        Claim("less variance at the small target than at the large one", s < l,
              f"{s:.3f} < {l:.3f} cm² (data 0.34 vs 0.42)"),
        Claim("the accuracy is bought with more variance at the remaining (large) target "
              "than when both are large", l > e, f"{l:.3f} > {e:.3f} cm²"),
    ]


@reproduction("todorov2002-sim4", title="Via points of different sizes: less variance at the small target (Sim 4, Fig. 3b)",
              source="Todorov & Jordan 2002, Fig. 3b, main text; Suppl. §3", trials=1000)
def sim4(ctx):
    # the three conditions run on the same noise draws (common random numbers), so the
    # comparisons between them are measured with less noise
    metrics, conds = sim4_model(ctx.trials, [ctx.rng(0) for _ in range(3)])
    claims = sim4_claims(metrics)
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), gridspec_kw=dict(width_ratios=[1, 1, 1.2]))
    colors = {"1 small": "tab:blue", "2 small": "tab:red", "equal": "0.5"}
    for ax, (name, j) in zip(axes[:2], SIM4_CONDITIONS.items()):
        sizes = np.full(len(SIM4_TARGETS), 90.0)
        sizes[j] = 25.0
        _paths_panel(ax, conds[name], SIM4_START, SIM4_TARGETS, f"'{name}': via point {j + 1} small", sizes=sizes)
    for name, cond in conds.items():
        _variance_panel(axes[2], cond, name, colors[name])
    axes[2].set_ylim(bottom=0)
    axes[2].legend(fontsize=8)
    axes[2].set_title(f"variance along the path ({ctx.trials} trials; dots: via points)", fontsize=9)
    fig.suptitle("Sim 4 (Fig. 3b): variance is reduced at the small target and grows elsewhere")
    ctx.save_figure(fig, "sim4")
    return metrics, claims


# --- Sims 5–6: throwing versus tracking its mean path --------------------------------------
def throw_task():
    """Sim 5: from (1, 0.3) m ± 4 cm, pass the release region (0.7, 0) m at 750 ms with the ball
    (position + 0.5 s × velocity at release) landing on (2.2, 0) m; stop at 900 ms anywhere.
    Returns (problem, plant, ball error rows (2, plant.n))."""
    plant = point_mass()
    n, P, V, c = plant.n, plant.index["pos"], plant.index["vel"], plant.index["extra"][0]
    N, k = step_of(STOP_MS) + 1, step_of(RELEASE_MS)
    ball = position_error(n, P, const=c, value=BALL_TARGET)
    ball[:, V] += FLIGHT_S * np.eye(2)
    w = 1.0 / (2 + 2)  # P = 2 positional constraints (release region, ball) + stopping
    Q = (CostBuilder(n, N).add(k, position_error(n, P, const=c, value=RELEASE_AT), w).add(k, ball, w)
         .add(-1, stop_error(n, V, plant.index["force"]), w).Q)
    return _problem(plant, Q, HAND_START, start_sd=HAND_START_SD), plant, ball


def tracking_task(mean_pos, plant, weight_scale=1.0):
    """Sim 6: track ``mean_pos`` (N, 2) at 10 times equally spaced over the movement (the last
    at the end), constant-1-state targets, no stopping term; weight 1/(P + 2) as printed, times
    ``weight_scale`` (1 in the reproduction; other values for the sensitivity sweep)."""
    N = mean_pos.shape[0]
    times = [int(round(j * N / TRACK_POINTS)) - 1 for j in range(1, TRACK_POINTS + 1)]
    w = weight_scale / (TRACK_POINTS + 2)
    Q = CostBuilder(plant.n, N).track(plant.index["pos"], mean_pos[times], plant.index["extra"][0], times, w).Q
    return _problem(plant, Q, HAND_START, start_sd=HAND_START_SD), times


def end_cross_cov(policy, mom=None) -> np.ndarray:
    """Cov(z[N-1], z[t]) for every t, z = [x; xhat] (exact): (N, 2n, 2n).

    With u = -L xhat the pair evolves as z' = F z + noise, F = [[A, -BL], [KH, A - BL - KH]]
    (the policy's own model as the plant), and the noise after t has zero mean given z[t]
    (control-dependent noise included), so Cov(z[s], z[t]) = F[s-1]…F[t] Cov(z[t]).
    """
    mom = moments(policy) if mom is None else mom
    pr = policy.problem
    A, B, H = pr.A, pr.B, pr.H
    out = np.empty_like(mom.cov)
    Phi = np.eye(mom.cov.shape[1])
    for t in range(policy.N - 1, -1, -1):
        out[t] = Phi @ mom.cov[t]
        if t:
            L, K = policy.L[t - 1], policy.K[t - 1]
            Phi = Phi @ np.block([[A, -B @ L], [K @ H, A - B @ L - K @ H]])
    return out


def throw_stats(policy, plant, ball):
    """Fig. 4b quantities from the exact moments: det of the position covariance, correlation
    of the end-point with the position at each time (mean over x, y), ball error (m)."""
    mom = moments(policy)
    P, V = plant.index["pos"], plant.index["vel"]
    cov = mom.x_cov
    det = np.array([np.linalg.det(c[np.ix_(P, P)]) for c in cov])
    cc = end_cross_cov(policy, mom)
    corr = np.array([np.mean([cc[t][i, i] / np.sqrt(cov[-1][i, i] * cov[t][i, i]) for i in P])
                     for t in range(policy.N)])
    k, n = step_of(RELEASE_MS), plant.n
    err = ball @ mom.x_mean[k][:n]             # the constant state is 1: E x is the ball error
    spread = float(np.trace(ball @ cov[k][:n, :n] @ ball.T))
    return dict(det=det, corr=corr, ball_rms=float(np.sqrt(err @ err + spread)),
                ball_bias=float(np.linalg.norm(err)), ball_sd=float(np.sqrt(spread)),
                mean_pos=policy.x_mean[:, P], speed=np.linalg.norm(policy.x_mean[:, V], axis=1))


def fig4_numbers(st, suffix: str) -> dict:
    k, e = step_of(RELEASE_MS), step_of(STOP_MS)
    w0 = step_of(FIG4_WINDOW_MS[0])
    win = _window(st["det"])
    return {
        f"end_release_var_ratio_{suffix}": float(st["det"][e] / st["det"][k]),
        f"end_var_over_peak_{suffix}": float(st["det"][e] / win.max()),
        f"peak_var_time_ms_{suffix}": float(ms_of(w0 + int(np.argmax(win)))),
        f"release_end_corr_{suffix}": float(st["corr"][k]),
        f"ball_error_{suffix}": st["ball_rms"],
        f"ball_bias_{suffix}": st["ball_bias"],
        f"ball_sd_{suffix}": st["ball_sd"],
        f"end_speed_{suffix}": float(st["speed"][-1]),
    }


def sim5_6_model():
    """Solve Sim 5 and Sim 6; return (metrics, policies, stats, plant)."""
    problem, plant, ball = throw_task()
    opt = solve(problem)
    track_problem, track_times = tracking_task(opt.x_mean[:, plant.index["pos"]], plant)
    track = solve(track_problem)
    pols = {"optimal": opt, "tracking": track}
    st = {name: throw_stats(p, plant, ball) for name, p in pols.items()}
    metrics = {}
    for name in st:
        metrics.update(fig4_numbers(st[name], name))
    k, V = step_of(RELEASE_MS), plant.index["vel"]
    xm = st["optimal"]["mean_pos"]
    metrics.update({
        "data_end_release_var_ratio": DATA_END_RELEASE_RATIO,
        "release_pos_mean_optimal": xm[k], "release_vel_mean_optimal": opt.x_mean[k, V],
        "backswing_min_x_optimal": float(xm[:, 0].min()),
        "reversal_time_ms_optimal": float(ms_of(int(np.argmin(xm[:, 0])))),
        "tracking_target_times_ms": [float(v) for v in ms_of(track_times)],
        # Fig. 4b on one common scale instead (both curves over the optimal's peak in the window)
        "end_var_tracking_over_peak_optimal": float(st["tracking"]["det"][-1] / _window(st["optimal"]["det"]).max()),
    })
    metrics.update(tracking_weight_sweep(opt, plant, ball))
    return metrics, pols, st, plant


def _window(det):
    return det[step_of(FIG4_WINDOW_MS[0]):step_of(FIG4_WINDOW_MS[1]) + 1]


def tracking_weight_sweep(opt, plant, ball, scales=TRACK_WEIGHT_SCALES) -> dict:
    """How Fig. 4b's tracking end variance depends on the tracking weight (the paper prints one,
    1/(P + 2)): end/peak variance in the window and the ball error (m, rms) for each
    ``scales[i]`` × the printed weight. The printed weight is the scale 1."""
    mean_pos = opt.x_mean[:, plant.index["pos"]]
    ratio, ball_rms = [], []
    for s in scales:
        st = throw_stats(solve(tracking_task(mean_pos, plant, s)[0]), plant, ball)
        ratio.append(float(st["det"][-1] / _window(st["det"]).max()))
        ball_rms.append(st["ball_rms"])
    return {"tracking_weight_scales": [float(s) for s in scales],
            "end_var_over_peak_tracking_vs_weight": ratio,
            "ball_error_tracking_vs_weight": ball_rms}


def sim5_6_claims(m) -> list[Claim]:
    return [
        Claim(f"optimal: variance accumulates after release (end/release variance ratio > 2; "
              f"data {DATA_END_RELEASE_RATIO})", m["end_release_var_ratio_optimal"] > 2.0,
              f"ratio {m['end_release_var_ratio_optimal']:.2f}"),
        Claim("tracking brings the end variance near 0 (end variance < 10 % of its peak in the window)",
              m["end_var_over_peak_tracking"] < 0.1,
              f"end/peak {m['end_var_over_peak_tracking']:.2f}, end/release {m['end_release_var_ratio_tracking']:.2f}"),
        Claim("release–end correlation ≈ 0.5 for the optimal controller (0.3–0.7)",
              0.3 <= m["release_end_corr_optimal"] <= 0.7, f"r = {m['release_end_corr_optimal']:.2f}"),
        Claim("release–end correlation ≈ 0 for the tracking controller (|r| < 0.2)",
              abs(m["release_end_corr_tracking"]) < 0.2, f"r = {m['release_end_corr_tracking']:.2f}"),
        Claim("the optimal controller's ball error is smaller",
              m["ball_error_optimal"] < m["ball_error_tracking"],
              f"{m['ball_error_optimal'] * 100:.1f} < {m['ball_error_tracking'] * 100:.1f} cm rms "
              f"(s.d. about the mean {m['ball_sd_optimal'] * 100:.1f} vs {m['ball_sd_tracking'] * 100:.1f})"),
        Claim("the backswing emerges: the optimal hand moves back past the release point and reverses "
              "before release (Fig. 4a)",
              m["backswing_min_x_optimal"] < RELEASE_AT[0] - 0.05 and m["reversal_time_ms_optimal"] < RELEASE_MS,
              f"min x {m['backswing_min_x_optimal']:.2f} m at {m['reversal_time_ms_optimal']:.0f} ms "
              f"(release at x = {RELEASE_AT[0]} m, {RELEASE_MS} ms)"),
    ]


@reproduction("todorov2002-sim5-6", title="Throwing: optimal control versus tracking its mean path (Sims 5–6, Fig. 4)",
              source="Todorov & Jordan 2002, Fig. 4, main text; Suppl. §3", trials=1000)
def sim5_6(ctx):
    metrics, pols, st, plant = sim5_6_model()
    claims = sim5_6_claims(metrics)
    # Monte Carlo trials: the Fig. 4a panels and a check of the exact correlation
    k, P = step_of(RELEASE_MS), plant.index["pos"]
    trials = {name: simulate(p, ctx.trials, ctx.rng(i)) for i, (name, p) in enumerate(pols.items())}
    for name, tr in trials.items():
        pos = tr.x[:, :, P]
        metrics[f"release_end_corr_{name}_mc"] = float(np.mean(
            [np.corrcoef(pos[:, k, i], pos[:, -1, i])[0, 1] for i in range(2)]))

    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5), gridspec_kw={"wspace": 0.35, "hspace": 0.38})
    axes = axes.ravel()
    colors = {"optimal": "k", "tracking": "tab:red"}
    for ax, (name, tr) in zip(axes[:2], trials.items()):
        pos = tr.x[:, :, P]
        for j in range(min(20, ctx.trials)):
            ax.plot(pos[j, :, 0], pos[j, :, 1], color="0.7", lw=0.6)
            ax.plot(pos[j, k, 0], pos[j, k, 1], ".", color="tab:orange", ms=4)
        ax.plot(*st[name]["mean_pos"].T, color=colors[name], lw=2)
        ax.plot(*RELEASE_AT, "o", mfc="none", mec="tab:orange", ms=12, label="release region")
        ax.plot(*HAND_START, "s", color="k", label="start")
        ax.set_aspect("equal"), ax.set_xlabel("x (m)"), ax.set_ylabel("y (m)")
        ax.set_title(f"{name}: ball error {metrics[f'ball_error_{name}'] * 100:.1f} cm rms = bias "
                     f"{metrics[f'ball_bias_{name}'] * 100:.1f} ⊕ s.d. {metrics[f'ball_sd_{name}'] * 100:.1f} cm\n"
                     "(dots: hand at release)", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    w0, w1 = step_of(FIG4_WINDOW_MS[0]), step_of(FIG4_WINDOW_MS[1])
    t_ms = ms_of(np.arange(w0, w1 + 1))
    for name in st:
        d_ = st[name]["det"][w0:w1 + 1]
        axes[2].plot(t_ms, d_ / d_.max(), color=colors[name], lw=2, label=name)
        axes[3].plot(t_ms, st[name]["corr"][w0:w1 + 1], color=colors[name], lw=2, label=name)
        # absolute: the generalized s.d. det(Σ)^(1/4) (cm) over the whole movement
        axes[4].plot(ms_of(np.arange(len(st[name]["det"]))), 100 * st[name]["det"] ** 0.25,
                     color=colors[name], lw=2, label=name)
    axes[4].axvspan(FIG4_WINDOW_MS[0], FIG4_WINDOW_MS[1], color="0.92", zorder=0, label="Fig. 4b window")
    axes[4].set_ylabel("positional s.d., det(Σ)^(1/4) (cm)")
    axes[4].set_title("absolute spread over the whole movement", fontsize=9)
    for ax in axes[2:5]:
        ax.axvline(RELEASE_MS, color="tab:orange", ls="--", lw=1)
        ax.set_xlabel("time (ms)")
        ax.legend(fontsize=8)
    axes[2].set_ylabel("positional variance (det, peak = 1)")
    axes[3].set_ylabel("correlation with end point")
    axes[2].set_title("Fig. 4b: variance, each normalized to its peak in the window (exact)", fontsize=9)
    axes[3].set_title("Fig. 4b: correlation with the end point (exact)", fontsize=9)
    ax = axes[5]
    sc = metrics["tracking_weight_scales"]
    ax.semilogx(sc, metrics["end_var_over_peak_tracking_vs_weight"], "o-", color="tab:red",
                label="tracking end / peak variance")
    ax.axhline(0.1, color="0.5", ls=":", lw=1, label="0.1 (\"near 0\" in the claim)")
    ax.axvline(1.0, color="0.7", lw=6, alpha=0.5, zorder=0, label="printed weight 1/(P + 2)")
    ax.set_xlabel("tracking weight / printed weight"), ax.set_ylabel("end / peak variance (window)")
    ax.set_ylim(0, None)
    tw = ax.twinx()
    tw.semilogx(sc, 100 * np.asarray(metrics["ball_error_tracking_vs_weight"]), "s--", color="0.3",
                label="tracking ball error")
    tw.axhline(100 * metrics["ball_error_optimal"], color="k", lw=1, label="optimal ball error")
    tw.set_ylabel("ball error (cm rms)"), tw.set_ylim(0, None)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = tw.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    ax.set_title("Sim 6 sensitivity: end variance and ball error\nagainst the tracking weight (not in the paper)",
                 fontsize=9)
    fig.suptitle("Sims 5–6 (Fig. 4): throwing, task-optimal versus trajectory-tracking control")
    ctx.save_figure(fig, "sim5_6")
    return metrics, claims
