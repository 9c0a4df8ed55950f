"""Todorov & Jordan 2002, Sims 3–4 (Fig. 3): via points.

Sim 3: the optimal controller lets variance grow between widely spaced targets; 16 extra
targets on the mean path flatten it. Sim 4: less variance at a small target, bought with more
at the remaining one. The plant, time convention and along-path variance: :mod:`.trajectory`.

Choices where the paper gives a figure but not its numbers (the constants below):

* Sim 3 layout (Fig. 3a inset): five widely spaced targets in a zig-zag, start (0, 0), then
  (10, 10), (20, 0), (30, 10), end (40, 0) cm: four 14-cm segments, 57 cm in 1,520 ms.
  Condition A: passage times that minimize the exact expected cost (:func:`optimize_passage_times`).
  Condition B: 16 extra targets, 4 per segment at 1/5..4/5 of the arc length of A's mean path
  between consecutive targets (Fig. 3a shows the gray targets spread along the path).
* Sim 4 layout (Fig. 3b): start (0, 0), targets (10, 10), (20, 0), end (30, 10) cm; the three
  times 550/950/1,400 ms are read as the two intermediate targets and the end (experiment 3's
  1.2–1.4 s time window; "the first or the second intermediate target" is small). "The spatial
  error at the smaller target was scaled by a factor of 2": its error rows are doubled (its
  quadratic cost × 4). A third condition with both targets large is the reference for "more
  variance at the remaining target".
* Modulation index: Suppl. §5, (max − min) / mean over the middle 60 % of the path.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import moments
from ...analysis.trajectory import modulation_index, nearest_index
from ...outputs.executor import run_map
from .. import paper, reproduction
from .criteria import Z, exceeds
from .figures import plot_sim3, plot_sim4
from .trajectory import (mean_weights, modulation_weights, ms_of, run_condition, solve, step_of,
                         variance_contrast, via_point_task)

# --- parameters (Suppl. §3; layouts chosen, see the module docstring) ----------------------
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
SIM4_START = (0.0, 0.0)
SIM4_TARGETS = ((0.10, 0.10), (0.20, 0.0), (0.30, 0.10))     # 2 via points + end, m
SIM4_PASSAGE_MS = (550, 950, 1400)
SMALL_ERROR_SCALE = 2.0                                      # error × 2 at the small target
SIM4_CONDITIONS = {"1 small": 0, "2 small": 1}               # condition -> small via point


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
    # standard errors over trials of the claimed differences (A and B paired trial by trial)
    at_A, mid_A = mean_weights(A["pv"], A["at_idx"]), mean_weights(A["pv"], A["mid_idx"])
    at_B, mid_B = mean_weights(B["pv"], B["at_idx"]), mean_weights(B["pv"], B["mid_idx"])
    metrics["var_between_minus_at_A_se"] = variance_contrast([(A["pv"], mid_A), (A["pv"], -at_A)])[1]
    metrics["modulation_index_A_minus_B_se"] = variance_contrast(
        [(A["pv"], modulation_weights(A["pv"])), (B["pv"], -modulation_weights(B["pv"]))])[1]
    metrics["var_at_targets_B_minus_A_se"] = variance_contrast([(B["pv"], at_B), (A["pv"], -at_A)])[1]
    metrics["var_between_targets_A_minus_B_se"] = variance_contrast([(A["pv"], mid_A), (B["pv"], -mid_B)])[1]
    return metrics, A, B, extra


def _z(effect, se):
    return f"{effect / se:.0f} s.e." if se > 0 else "s.e. 0"


def sim3_claims(m) -> list:
    vA, bA, vB, bB = (m[k] for k in ("var_at_targets_A", "var_between_targets_A",
                                      "var_at_targets_B", "var_between_targets_B"))
    mA, mB = m["modulation_index_A"], m["modulation_index_B"]
    crit = (f"the difference exceeds 0 by more than {Z:g} standard errors over trials (delta method on the "
            f"along-path variances, A and B paired trial by trial)")
    where = "Fig. 3a; main text; Suppl. Notes §3 (Sim 3)"
    ab = "Compared to A, the predicted variability increases at the original targets and decreases between them."
    return [
        paper("A: variance at the intermediate targets is smaller than between them",
              exceeds(bA - vA, m["var_between_minus_at_A_se"]),
              f"{vA:.3f} < {bA:.3f} cm², {_z(bA - vA, m['var_between_minus_at_A_se'])} (data 0.14 vs 0.26)",
              quote="In A, the optimal feedback controller (with target passage times that were also optimized; "
                    "Sim 3) minimizes errors in passing through the targets by allowing path variability "
                    "between the targets (Fig. 3a).", where=where, criterion=crit),
        paper("B is flatter than A (smaller modulation index, Suppl. §5)",
              exceeds(mA - mB, m["modulation_index_A_minus_B_se"]),
              f"{mB:.2f} < {mA:.2f}, {_z(mA - mB, m['modulation_index_A_minus_B_se'])} "
              f"(experiment 2 data: 1.43 vs 2.10)",
              quote="In B, the increased number of targets suppresses trajectory redundancy, and so the predicted "
                    "path variability becomes more nearly constant throughout the movement.", where=where,
              criterion=crit + "; the modulation index's maximum and minimum points held fixed"),
        paper("compared with A, B's variance is larger at A's targets",
              exceeds(vB - vA, m["var_at_targets_B_minus_A_se"]),
              f"B {vB:.3f} vs A {vA:.3f} cm², {_z(vB - vA, m['var_at_targets_B_minus_A_se'])} (data 0.18 vs 0.14)",
              quote=ab, where=where, criterion=crit),
        paper("compared with A, B's variance is smaller between A's targets",
              exceeds(bA - bB, m["var_between_targets_A_minus_B_se"]),
              f"B {bB:.3f} vs A {bA:.3f} cm², {_z(bA - bB, m['var_between_targets_A_minus_B_se'])} "
              f"(data 0.18 vs 0.26)", quote=ab, where=where, criterion=crit),
    ]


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
    fig = plot_sim3(metrics, A, B, extra, SIM3_START, SIM3_TARGETS, PAPER_PASSAGE_MS, ctx.trials,
                    "Sim 3 (Fig. 3a): the optimal controller lets variance grow between the targets")
    ctx.save_figure(fig, "sim3")
    return metrics, claims


# --- Sim 4: targets of different sizes -----------------------------------------------------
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
    # standard errors over trials (the three conditions paired trial by trial), averaged over
    # the two conditions as the variances are
    def at(c, j):
        return conds[c]["pv"], mean_weights(conds[c]["pv"], [conds[c]["at_idx"][j]]) / len(SIM4_CONDITIONS)

    large_small, large_equal = [], []
    for c, j in SIM4_CONDITIONS.items():
        pv, w = at(c, 1 - j)
        large_small += [(pv, w), (conds[c]["pv"], -at(c, j)[1])]
        pv_e, w_e = at("equal", 1 - j)
        large_equal += [(pv, w), (pv_e, -w_e)]
    metrics["var_large_minus_small_se"] = variance_contrast(large_small)[1]
    metrics["var_large_minus_equal_se"] = variance_contrast(large_equal)[1]
    return metrics, conds


def sim4_claims(m) -> list:
    s, l, e = m["var_small_target"], m["var_large_target"], m["var_large_targets_when_equal"]
    crit = (f"the difference exceeds 0 by more than {Z:g} standard errors over trials (delta method on the "
            f"along-path variances, conditions paired trial by trial)")
    where = "Fig. 3b; main text; Suppl. Notes §3 (Sim 4)"
    return [
        paper("less variance at the small target than at the large one",
              exceeds(l - s, m["var_large_minus_small_se"]),
              f"{s:.3f} < {l:.3f} cm², {_z(l - s, m['var_large_minus_small_se'])} (data 0.34 vs 0.42)",
              quote="Passing through a smaller target requires increased accuracy, which the optimal controller "
                    "(Sim 4) achieves", where=where, criterion=crit),
        paper("the accuracy is bought with more variance at the remaining (large) target "
              "than when both are large", exceeds(l - e, m["var_large_minus_equal_se"]),
              f"{l:.3f} > {e:.3f} cm², {_z(l - e, m['var_large_minus_equal_se'])}",
              quote="by increasing variability elsewhere—in particular at the remaining targets (Fig. 3b).",
              where=where, criterion=crit),
    ]


@reproduction("todorov2002-sim4", title="Via points of different sizes: less variance at the small target (Sim 4, Fig. 3b)",
              source="Todorov & Jordan 2002, Fig. 3b, main text; Suppl. §3", trials=1000)
def sim4(ctx):
    # the three conditions run on the same noise draws (common random numbers), so the
    # comparisons between them are measured with less noise
    metrics, conds = sim4_model(ctx.trials, [ctx.rng(0) for _ in range(3)])
    claims = sim4_claims(metrics)
    ctx.save_figure(plot_sim4(conds, SIM4_START, SIM4_TARGETS, SIM4_CONDITIONS, ctx.trials), "sim4")
    return metrics, claims
