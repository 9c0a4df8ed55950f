"""Todorov & Jordan 2002, Sim 10 (Fig. 6f left): learning a postural feedback law on the
telescopic pole; redundancy is exploited long before the optimal law is reached. Plant:
:mod:`.pole`.

Choices (where the paper leaves a number open; each is a module constant):

* The task (M = 2, hold the end effector at 0.6 m): cost of a law = the Monte Carlo mean over
  100 trials of 2 s of Σ_{k=100..199} [(1/(P + 2))(z_k − 0.6)² + (r/P)|u_k|²], P = 100 (the
  first second discarded), all evaluations of one run on the same noise (common random
  numbers, Ng & Jordan's PEGASUS).
* The stationary law is u = −L x̂ (24 parameters: 3 × 8, the constant column being the
  feedforward), x̂ from the stationary filter K* of the optimal law; the optimal stationary law
  (L*, K*) is the middle (t = 2 s) of a 4-s finite-horizon LQG with the same per-step cost
  (gains stationary to ~1e-5). Initial law: the optimal open-loop (constant) command, from
  :func:`mjofc.controllers.open_loop.optimal_open_loop` on the same 4-s problem (its middle
  value).
* Nelder–Mead: scipy's default initial simplex (the same rule as Matlab's fminsearch: +5 % of
  non-zero entries, 0.00025 for zero ones), tolerances 0, stopped after the evaluation budget
  (5,000, as in the paper; 5 runs). One evaluation takes ~2–4 ms, so the paper's full size
  (25,000 evaluations) takes 1–2 min on 2 cores and is the default; ``--quick`` uses 2 runs of
  2,000 evaluations; ``--trials`` sets the trials per evaluation (100 as in the paper).
* "Redundancy is useful long before the optimal law": the ratio reshuffled/observed end-effector
  variance of the best law found grows over that of the initial law by more than 3 standard
  errors while at least 10 % of the cost excess (initial − optimal) is left. A law optimized on
  a run's fixed noise draws looks better on them than it is, so the ratio is measured on fresh
  draws (:data:`FRESH_TRIALS` trials, another seed), its s.e. by resampling those trials
  (:data:`BOOTSTRAP` resamples, the initial and the best law on the same resampled trials).
  "Learning lowers the cost" is a check: the reported cost is the running minimum.
* :class:`PostureEvaluator` runs its own time loop rather than
  :func:`mjofc.controllers.linear_sim.simulate`: a stationary law evaluated thousands of times
  on one fixed set of noise draws (drawn once, reused by every evaluation), with the cost
  summed over the kept steps only.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import sqrt_psd
from ....controllers.open_loop import optimal_open_loop
from ...outputs.executor import run_map
from .. import check, paper, reproduction
from .criteria import Z, exceeds
from .figures_pole import plot_sim10
from .pole import EFFORT_R, level_rows, pole, processes, solve

# --- parameters (Suppl. §3; choices in the module docstring) -------------------------------
POSTURE_HEIGHT, POSTURE_STEPS, POSTURE_SKIP = 0.6, 200, 100              # m, steps, steps
POSTURE_DESIGN_STEPS = 401             # 4-s horizon for the stationary optimum
EVALUATIONS, RUNS = 5000, 5            # Sim 10 (paper)
EVALUATIONS_QUICK, RUNS_QUICK = 2000, 2
CURVE_EVERY = 50                       # Sim 10 curves: every 50 evaluations
FRESH_TRIALS, BOOTSTRAP = 1000, 200    # the claim's variances: fresh draws, resampled
EXCESS_LEFT = 0.1                      # "long before the optimum": ≥ 10 % of the cost excess left


# --- build and solve -----------------------------------------------------------------------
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
    pol = solve(prob, prob.Q, rtol=1e-12)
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


# --- simulate and measure ------------------------------------------------------------------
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
        cost, ee, jnt = self.samples(L)
        if not np.isfinite(cost):
            return np.inf, np.inf, np.inf
        return float(cost), float(ee.var(1, ddof=1).mean()), float(jnt.var(1, ddof=1).sum(1).mean())

    def samples(self, L: np.ndarray):
        """(cost, end-effector error (kept steps, trials), joint lengths (kept steps, trials, M))
        of the law ``L`` on this evaluator's noise draws."""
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
        return cost / self.trials, ee, jnt


def variance_ratio_boot(samples, rng, resamples: int = BOOTSTRAP):
    """Observed and reshuffled end-effector variance of each law's ``samples`` ({name: (cost, ee,
    jnt)} on the same noise draws), and ``resamples`` replicates of both on trials resampled with
    replacement (the same resample for every law). Returns {name: (observed, reshuffled,
    observed (resamples,), reshuffled (resamples,))}."""
    trials = next(iter(samples.values()))[1].shape[1]
    idx = rng.integers(0, trials, (resamples, trials))
    out = {}
    for name, (_, ee, jnt) in samples.items():
        obs = np.array([ee[:, i].var(1, ddof=1).mean() for i in idx])
        resh = np.array([jnt[:, i].var(1, ddof=1).sum(1).mean() for i in idx])
        out[name] = (float(ee.var(1, ddof=1).mean()), float(jnt.var(1, ddof=1).sum(1).mean()), obs, resh)
    return out


def _learning_run(args) -> dict:
    """One Nelder–Mead run of Sim 10 (module level: picklable)."""
    import scipy.optimize
    evaluations, trials, seed = args
    design = posture_design()
    ev = PostureEvaluator(design, trials, np.random.default_rng(seed))
    shape = design["L_open"].shape
    hist, best_law = [], [np.inf, design["L_open"]]

    def f(p):
        v = ev(p.reshape(shape))
        hist.append(v)
        if v[0] < best_law[0] and len(hist) <= evaluations:   # the best law within the budget
            best_law[:] = [v[0], p.reshape(shape).copy()]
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
    # the claim's variances: the initial and the best law on fresh noise draws
    fresh = PostureEvaluator(design, FRESH_TRIALS, np.random.default_rng(list(seed) + [1]))
    boot = variance_ratio_boot({"initial": fresh.samples(design["L_open"]), "best": fresh.samples(best_law[1])},
                               np.random.default_rng(list(seed) + [2]))
    return {"evaluations": int(len(h)), "marks": marks + 1, "cost": best[marks], "fresh": boot,
            "observed": h[arg[marks], 1], "reshuffled": h[arg[marks], 2],
            "cost_initial": float(h[0, 0]), "cost_final": float(best[-1]),
            "observed_initial": float(h[0, 1]), "reshuffled_initial": float(h[0, 2]),
            "cost_optimal": opt[0], "observed_optimal": opt[1], "reshuffled_optimal": opt[2],
            "stationarity": design["stationarity"], "message": str(res.message)}


# --- reproduction --------------------------------------------------------------------------
@reproduction("todorov2002-sim10", title="Learning a postural feedback law: redundancy used before the optimum (Sim 10, Fig. 6f left)",
              source="Todorov & Jordan 2002, Fig. 6f (left), main text; Suppl. §3", trials=100)
def sim10(ctx):
    runs, evals = (RUNS_QUICK, EVALUATIONS_QUICK) if ctx.quick else (RUNS, EVALUATIONS)
    jobs = [(evals, ctx.trials, [ctx.seed, 10, i]) for i in range(runs)]
    out = run_map(_learning_run, jobs, label="sim10 run", processes=processes(ctx))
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
    fig = plot_sim10(marks, cost, co, np.array(metrics["observed_ee_var_curve"]),
                     np.array(metrics["reshuffled_ee_var_curve"]), metrics["observed_ee_var_optimal"],
                     metrics["reshuffled_ee_var_optimal"], metrics["evaluations_to_half_optimal_gap"],
                     runs=runs, trials=ctx.trials)
    ctx.save_figure(fig, "sim10")
    # reshuffled/observed of the best law over the initial one, on fresh draws (runs averaged as
    # the curves are); its s.e. from the resampled trials
    fr = [o["fresh"] for o in out]
    avg_f = lambda law, j: np.mean([f[law][j] for f in fr], axis=0)
    growth = (avg_f("best", 1) / avg_f("best", 0)) / (avg_f("initial", 1) / avg_f("initial", 0))
    growth_b = (avg_f("best", 3) / avg_f("best", 2)) / (avg_f("initial", 3) / avg_f("initial", 2))
    log_g, se_g = float(np.log(growth)), float(np.std(np.log(growth_b), ddof=1))
    metrics["reshuffled_over_observed_fresh"] = {"initial": float(avg_f("initial", 1) / avg_f("initial", 0)),
                                                 "best": float(avg_f("best", 1) / avg_f("best", 0))}
    metrics["ratio_growth_fresh"] = float(growth)
    metrics["log_ratio_growth_fresh_se"] = se_g
    every = bool(np.all(obs_c[excess_c >= EXCESS_LEFT] < resh_c[excess_c >= EXCESS_LEFT]))
    claims = [
        check("learning lowers the cost of the feedback law (every run; the reported cost is the running "
              "minimum, so it cannot rise)",
              bool(cf < c0 and all(o["cost_final"] < o["cost_initial"] for o in out)),
              f"{c0:.6f} → {cf:.6f} (optimal law {co:.6f}); {(c0 - cf) / (c0 - co):.0%} of the way"),
        paper("redundancy is exploited long before the optimal law is reached: reshuffled/observed end-effector "
              "variance grows during learning while the cost is still far from optimal",
              exceeds(log_g, se_g) and excess_c[-1] >= EXCESS_LEFT,
              f"on fresh draws reshuffled/observed {metrics['reshuffled_over_observed_fresh']['initial']:.2f} → "
              f"{metrics['reshuffled_over_observed_fresh']['best']:.2f} ({growth:.2f}×, log {log_g:.2f} = "
              f"{log_g / se_g:.1f} s.e.) with {excess_c[-1]:.0%} of the cost excess left; on the learning draws "
              f"{ratio[0]:.2f} → {ratio[-1]:.2f} (optimal law {ratio_opt:.1f}), observed < reshuffled at every "
              f"evaluation with ≥ {EXCESS_LEFT:.0%} excess left: {every}; {where}; gap initial {gap0 * 1e4:.3f}, "
              f"final {gap[-1] * 1e4:.3f}, optimal {gap_opt * 1e4:.3f} cm²",
              quote="The algorithm quickly discovered that redundancy is useful—long before the optimal feedback "
                    "law was found (Fig. 6f, left).", where="Fig. 6f (left); main text; Suppl. Notes §3 (Sim 10)",
              criterion=f"log(reshuffled/observed of the best law ÷ that of the initial law) exceeds 0 by more "
                        f"than {Z:g} standard errors (bootstrap over {FRESH_TRIALS} fresh trials), with at least "
                        f"{EXCESS_LEFT:.0%} of the cost excess (initial − optimal) left"),
    ]
    return metrics, claims
