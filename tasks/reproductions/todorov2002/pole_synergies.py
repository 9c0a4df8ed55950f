"""Todorov & Jordan 2002, Sim 7 (Fig. 6a–b): the telescopic pole passing four targets; a frozen
intermediate joint (M = 3) and few synergies (M = 10). Plant and targets: :mod:`.pole`.

Choices (where the paper leaves a number open; each is a module constant):

* Number of synergies (Fig. 6b) = rank of L[t] (all 4M columns, the constant included) with
  the singular-value tolerance 1e-6 × the largest singular value of L over the whole movement.
  The spectrum has a gap of ~11 decades (the non-zero σ are > 1e-5 of the largest, the rest
  < 1e-15), so any tolerance between 1e-12 and 1e-6 gives the same ranks. The rank bound is
  structural: Sx[t] has rank ≤ the number of targets still ahead, and u[t] reaches a position
  two steps later (u → force → velocity → position), so the rank drops at the control one step
  before each target.
* Sim 7 statistics: s.d. over trials at each time, "averaged over time" over k = 1..N−1 (the
  start is deterministic); "mean range" = max − min over time of the mean.
* Criteria. "Keeping X_2 constant": X2's sampled mean stays at its (deterministic) start value
  within sampling error, |mean − start| < 4 s.e. (s.e. = s.d./√n) at every time at which X2
  varies over trials (k ≥ 3; Bonferroni over the ~100 times: a family-wise false-alarm rate
  below 1 %). "Fluctuates as
  much as": X2's s.d. within ±25 % of the mean s.d. of X1 and X3 (the paper prints no number);
  "substantially more than the end-effector": above that band, X2's s.d. > 1.25 × the end
  effector's. The rank bound and the one-per-target drops are structural (see above): they are
  reported as checks.
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import moments, simulate
from ...sim.closed_loop import run_closed_loop
from .. import check, paper, reproduction
from .figures_pole import plot_sim7
from .pole import DT, TARGET_OFFSETS, TARGET_TIMES, level_rows, pole, target_steps

# --- parameters (Suppl. §3; choices in the module docstring) -------------------------------
SIM7_M = (3, 10)
RANK_RTOL = 1e-6                       # synergy count: σ > 1e-6 · max σ over the movement
CONSTANT_Z = 4.0                       # "constant": |mean − start| < 4 s.e. at every time (Bonferroni)
AS_MUCH_AS = 0.25                      # "as much as": within ±25 %


# --- measure -------------------------------------------------------------------------------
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
            "ee_mean": z.mean(0), "ee_sd": z.std(0, ddof=1), "trials": x.shape[0]}


def drops_follow_targets(rank: np.ndarray, steps) -> tuple[bool, list[int]]:
    """True when the rank is non-increasing, every drop is by one, and there is one drop per
    target, at most two steps before it (u[t] reaches a position at t + 2)."""
    r = np.asarray(rank)
    d = np.flatnonzero(np.diff(r) != 0) + 1
    ok = bool(np.all(np.diff(r) <= 0) and np.all(np.diff(r)[d - 1] == -1) and len(d) == len(steps))
    ok = ok and all(s - 2 <= t <= s for t, s in zip(d, steps))
    return ok, [int(t) for t in d]


# --- reproduction --------------------------------------------------------------------------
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
    # X2's mean against its start value, in standard errors, at every time at which X2 varies over
    # trials (s.d. > 1 µm: from k = 3 on; a control reaches a position through force and velocity)
    vary = np.flatnonzero(s3["jnt_sd"][:, 1] > 1e-6)
    z2 = (s3["jnt_mean"][vary, 1] - s3["jnt_mean"][0, 1]) / (s3["jnt_sd"][vary, 1] / np.sqrt(s3["trials"]))
    metrics["x2_mean_max_abs_z_M3"] = float(np.abs(z2).max())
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
    ctx.save_figure(plot_sim7(s3, st[10]["rank"], st[10]["syn"], ctx.plant, DT, TARGET_TIMES,
                              TARGET_OFFSETS, RANK_RTOL), "sim7")

    r1, r3 = metrics["x1_mean_range_M3"], metrics["x3_mean_range_M3"]
    r2 = metrics["x2_mean_range_M3"]
    sd1, sd2, sd3, sde = (metrics[k] for k in ("x1_sd_M3", "x2_sd_M3", "x3_sd_M3", "ee_sd_M3"))
    rank = st[10]["rank"]
    ok, drops = drops_follow_targets(rank, target_steps())
    z2max = metrics["x2_mean_max_abs_z_M3"]
    ratio2 = 2 * sd2 / (sd1 + sd3)
    where = "Fig. 6a; main text; Suppl. Notes §3 (Sim 7)"
    fluct = "X_2 fluctuates as much as X_1 and X_3"
    claims = [
        paper("M = 3: the mean of X2 stays constant (X1 and X3 carry the movement)", z2max < CONSTANT_Z,
              f"X2's mean within {z2max:.1f} s.e. of its start at every time; mean ranges X1 {r1 * 100:.2f}, "
              f"X2 {r2 * 100:.3f}, X3 {r3 * 100:.2f} cm (exact X2 range "
              f"{metrics['exact_x_mean_range_M3'][1] * 100:.1e} cm)",
              quote="The optimal controller (Sim 7) seems to be keeping X_2 constant and only using X_1 and X_3 "
                    "to accomplish the task.", where=where,
              criterion=f"|mean X2 − its start| < {CONSTANT_Z:g} standard errors over the {ctx.trials} trials at "
                        f"every one of the {len(vary)} times at which X2 varies (Bonferroni: family-wise false "
                        f"alarm < 1 %)"),
        paper("M = 3: X2 fluctuates as much as X1 and X3 (s.d. within ±25 % of their mean s.d.)",
              abs(ratio2 - 1) <= AS_MUCH_AS,
              f"s.d. X1 {sd1 * 100:.2f}, X2 {sd2 * 100:.2f}, X3 {sd3 * 100:.2f} cm; ratio {ratio2:.2f}",
              quote=fluct, where=where,
              criterion=f"{1 - AS_MUCH_AS:g} ≤ s.d.(X2) / mean s.d.(X1, X3) ≤ {1 + AS_MUCH_AS:g} (two-sided; "
                        f"'as much as' read as equal within a quarter, the paper prints no number)"),
        paper("M = 3: X2 fluctuates substantially more than the end effector", sd2 > (1 + AS_MUCH_AS) * sde,
              f"s.d. X2 {sd2 * 100:.2f} vs end effector {sde * 100:.2f} cm ({sd2 / sde:.2f}×)",
              quote=fluct + " , and substantially more than the end-effector (Fig. 6a).", where=where,
              criterion=f"s.d.(X2) > {1 + AS_MUCH_AS:g} × s.d.(end effector): above the band that 'as much as' "
                        f"allows"),
        check("M = 10: at most 4 of the 19 control dimensions are used at any time (structural: rank L[t] ≤ "
              "the number of targets ahead)",
              int(rank.max()) <= 4, f"max rank {int(rank.max())} of {metrics['control_dims_M10']}"),
        check("M = 10: one synergy fewer after each target (structural: one target fewer ahead)", ok,
              f"rank drops at control steps {drops} (targets at steps {target_steps()}); "
              f"ranks in the four segments {[int(rank[s - 12]) for s in target_steps()]}"),
    ]
    return metrics, claims
