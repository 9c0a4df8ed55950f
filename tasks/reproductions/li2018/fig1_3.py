r"""Li et al. 2018, §2.1, Figs 1–3: initial versus terminal vision with one policy (Beaubaton &
Hay 1986). Four vision conditions — full, none, vision in the initial half, in the terminal
half — of a 0.5-m single-joint reach, all driven by the same (K, L).

Choices (the paper leaves them open):

* Distance: 0.5 m. The text prints no distance for Fig. 1; 0.5 m is the paper's single-joint
  reach everywhere it is printed (Figs 4–6: "initially 0.5 m away"). The text says the fast
  (< 0.45 s) and slow (> 0.6 s) groups were "about a quarter" of the trials each; the fractions
  obtained are reported (``fraction_fast``, ``fraction_slow``), not tuned.
* "Vision in the initial/terminal half of the path" is a time gate: the time at which the
  expected full-vision hand path (the mean of the simulated process,
  :func:`mjofc.controllers.infinite_horizon.expected_path`; the 1,000-trial mean crosses within
  a millisecond of it) has covered half the distance.
* Fig. 3 end points: each trial's hand position at its own movement end (the duration of
  :mod:`.common`), the end point of a pointing movement as Beaubaton & Hay measured it; the
  1-s end points are Fig. 1b's (``endpoint_sd_{condition}``). Trials that never settle use the
  window's last sample. The same groups at 1 s are reported beside them
  (``endpoint_sd_gap_{fast,slow}_at_1s``).

Claims (criteria in :mod:`.common`: 3 standard errors): terminal vision more accurate than
initial vision; terminal ≈ full and initial ≈ none (no difference of 3 s.e.); Fig. 3's smaller
gap for slow trials, judged on the difference of the gaps (``endpoint_sd_gap_difference_se``,
in s.e.; delta-method s.e. of each group's s.d.). At 0.5 m the grouping puts ≈ 10–12 % of the
trials below 0.45 s and ≈ 40 % above 0.6 s (the paper: "about a quarter" each), so the fast
groups hold ≈ 100–125 trials per condition and their s.d. has a ≈ 11 % s.e.; the difference of
the gaps is 3.9 s.e. in the default run (linear plant, 1,000 trials, seed 0; seeds 1–7: 3.6,
3.7, 2.0, 4.7, 4.0, 4.8, 5.5; MuJoCo plant, seed 0: 3.2), so the claim holds there with little
margin. At 1 s the gaps do not differ that way (seed 0: −1.8 s.e.).
"""

from __future__ import annotations

import numpy as np

from ....controllers.infinite_horizon import expected_path
from .. import paper, reproduction
from .common import (ARM_DISTANCE, DT, ENDPOINT_TIME, F, SE_CRITERION, VISION, Condition, arm_state, durations,
                     end_at_duration, fingerprint, fingerprint_claim, policy, sd_se, simulate_conditions, z_score)
from .figures import plot_fig1, plot_fig2, plot_fig3

# --- parameters (Li et al. 2018, §2.1; choices in the module docstring) ----------------------
FIG1_WINDOW = 1.2              # s simulated (end points at 1 s, durations need > 1 s)
FAST_MAX, SLOW_MIN = 0.45, 0.6  # s, Fig. 3 groups
VISION_CONDITIONS = ("full", "none", "initial", "terminal")


# --- build -----------------------------------------------------------------------------------
def vision_conditions(half_time: float):
    """The four conditions; vision is gated off before or after ``half_time`` (s)."""
    x0 = arm_state(-ARM_DISTANCE)
    T = FIG1_WINDOW
    gates = {"full": (), "none": ((VISION, 0.0, T),), "initial": ((VISION, half_time, T),),
             "terminal": ((VISION, 0.0, half_time),)}
    return [Condition(c, x0, T, gates[c]) for c in VISION_CONDITIONS]


def half_path_time(pol) -> float:
    """When the expected full-vision hand path has covered half the distance (s)."""
    X = expected_path(pol, arm_state(-ARM_DISTANCE), FIG1_WINDOW, dt=DT)
    return float(np.flatnonzero(F * X[:, 0] >= -ARM_DISTANCE / 2)[0] * DT)


def _mm(x):
    return "n/a" if x is None else f"{1e3 * x:.2f}"


def _z(x):
    return "n/a" if x is None else f"{x:.2f}"


@reproduction("li2018-fig1-3", title="Initial vs terminal vision with one policy (Figs 1–3)",
              source="Li, Mazzoni, Song & Qian 2018, §2.1, Figs 1–3 (Beaubaton & Hay 1986)", trials=1000, plants=("linear", "mujoco"))
def fig1_3(ctx):
    """Four vision conditions (full, none, initial half, terminal half), end points at 1 s,
    s.d. against time, and fast (< 0.45 s) versus slow (> 0.6 s) trials. Figs 1–3 are one
    reproduction: they share one simulation."""
    # solve, then simulate every condition with that one policy
    pol = policy("arm")
    half = half_path_time(pol)
    conds = vision_conditions(half)
    res = simulate_conditions(pol, conds, ctx.trials, [[ctx.seed, 10, i] for i in range(4)], quick=ctx.quick, plant=ctx.plant)

    # measure
    data = {c.name: r for c, r in zip(conds, res)}
    k_end = int(round(ENDPOINT_TIME / DT))
    t = np.arange(data["full"]["e"].shape[1]) * DT
    end = {c: data[c]["e"][:, k_end] for c in VISION_CONDITIONS}
    dur = {c: durations(np.abs(data[c]["v"])) for c in VISION_CONDITIONS}
    stop = {c: end_at_duration(data[c]["e"], dur[c]) for c in VISION_CONDITIONS}
    sd = {c: float(end[c].std(ddof=1)) for c in VISION_CONDITIONS}
    groups = {"fast": {c: dur[c] < FAST_MAX for c in VISION_CONDITIONS},
              "slow": {c: dur[c] > SLOW_MIN for c in VISION_CONDITIONS}}
    metrics = {f"endpoint_sd_{c}": sd[c] for c in VISION_CONDITIONS}
    gap_se = {}
    for g, sel in groups.items():
        for suffix, pts in (("", stop), ("_at_1s", end)):
            gsd = {c: sd_se(pts[c][sel[c]]) if sel[c].sum() > 2 else (float("nan"), float("nan"))
                   for c in VISION_CONDITIONS}
            gap = (gsd["initial"][0] + gsd["none"][0]) / 2 - (gsd["terminal"][0] + gsd["full"][0]) / 2
            gap_se[g + suffix] = (float(gap), float(np.sqrt(sum(x[1] ** 2 for x in gsd.values())) / 2))
            metrics[f"endpoint_sd_gap_{g}{suffix}"] = float(gap) if np.isfinite(gap) else None
            for c in VISION_CONDITIONS:
                metrics[f"endpoint_sd_{g}_{c}{suffix}"] = gsd[c][0] if np.isfinite(gsd[c][0]) else None
        for c in VISION_CONDITIONS:
            metrics[f"n_{g}_{c}"] = int(sel[c].sum())
    # the statistics behind the claims (module docstring): s.e. of each s.d., differences in s.e.
    sd_err = {c: sd_se(end[c]) for c in VISION_CONDITIONS}
    metrics["endpoint_sd_se"] = {c: sd_err[c][1] for c in VISION_CONDITIONS}
    metrics["endpoint_sd_difference_se"] = {
        f"{a}-{b}": z_score(sd_err[a], sd_err[b])
        for a, b in (("initial", "terminal"), ("terminal", "full"), ("initial", "none"))}
    for suffix in ("", "_at_1s"):
        z = z_score(gap_se["fast" + suffix], gap_se["slow" + suffix])
        metrics[f"endpoint_sd_gap_difference_se{suffix}"] = float(z) if np.isfinite(z) else None
        metrics[f"endpoint_sd_gap_se{suffix}"] = {g: gap_se[g + suffix][1] for g in groups}
    n_all = sum(len(d) for d in dur.values())
    metrics.update(
        distance_m=ARM_DISTANCE, half_path_time_s=half,
        half_path_time_mc_s=float(np.flatnonzero(data["full"]["e"].mean(0) >= -ARM_DISTANCE / 2)[0] * DT),
        fraction_fast=float(sum(groups["fast"][c].sum() for c in VISION_CONDITIONS) / n_all),
        fraction_slow=float(sum(groups["slow"][c].sum() for c in VISION_CONDITIONS) / n_all),
        mean_duration_s={c: float(np.mean(dur[c][np.isfinite(dur[c])])) for c in VISION_CONDITIONS},
        unsettled_trials={c: int(np.isinf(dur[c]).sum()) for c in VISION_CONDITIONS},
        policy_fingerprint=fingerprint(pol), policy_cost=pol.cost)
    sd_t = {c: data[c]["e"].std(0, ddof=1) for c in VISION_CONDITIONS}

    # plot
    plot_fig1(ctx, conds, data, t, end, half)
    plot_fig2(ctx, t, sd_t, half)
    plot_fig3(ctx, stop, end, groups, FAST_MAX, SLOW_MIN)

    # claims (criteria: module docstring and :mod:`.common`)
    zd = metrics["endpoint_sd_difference_se"]
    z_gap = metrics["endpoint_sd_gap_difference_se"]
    sds = "s.d. at 1 s (mm): " + ", ".join(f"{c} {1e3 * sd[c]:.2f} ± {1e3 * sd_err[c][1]:.2f}" for c in VISION_CONDITIONS)
    claims = [
        paper("end-point s.d.: terminal vision more accurate than initial vision (Fig. 1b)",
              zd["initial-terminal"] > SE_CRITERION,
              f"{sds}; initial − terminal = {zd['initial-terminal']:.1f} s.e.",
              quote="the terminal-vision condition was more accurate than the initial-vision condition",
              where="Fig. 1b caption; §2.1",
              criterion="end-point s.d. at 1 s, initial minus terminal, more than 3 standard errors "
                        "(delta-method s.e. of each s.d.)"),
        paper("end-point s.d.: terminal similar to full vision, initial similar to no vision (Fig. 1b)",
              abs(zd["terminal-full"]) < SE_CRITERION and abs(zd["initial-none"]) < SE_CRITERION,
              f"{sds}; terminal − full = {zd['terminal-full']:+.1f} s.e., initial − none = {zd['initial-none']:+.1f} s.e.",
              quote="the terminal-and initial-vision conditions were similar to the full- and no-vision conditions, "
                    "respectively",
              where="Fig. 1b caption; §2.1",
              criterion="each pair's end-point s.d. at 1 s differ by less than 3 standard errors of the difference "
                        "(no difference detectable at the run's trial count)"),
        paper("the initial/none minus terminal/full gap in end-point s.d. is smaller for slow trials (Fig. 3; "
              "end points at each trial's movement end)",
              z_gap is not None and z_gap > SE_CRITERION,
              f"gap fast {_mm(metrics['endpoint_sd_gap_fast'])} ± {_mm(gap_se['fast'][1])} mm "
              f"({metrics['fraction_fast']:.0%} of trials), slow {_mm(metrics['endpoint_sd_gap_slow'])} ± "
              f"{_mm(gap_se['slow'][1])} mm ({metrics['fraction_slow']:.0%} of trials): difference "
              f"{_z(z_gap)} s.e.; at 1 s instead: fast "
              f"{_mm(metrics['endpoint_sd_gap_fast_at_1s'])}, slow {_mm(metrics['endpoint_sd_gap_slow_at_1s'])} mm "
              f"({_z(metrics['endpoint_sd_gap_difference_se_at_1s'])} s.e.; module docstring)",
              quote="the differences in end-point accuracy between the initial/no-vision conditions and the "
                    "terminal/full vision conditions were smaller for the slow trials",
              where="Fig. 3; §2.1",
              criterion="the fast trials' gap exceeds the slow trials' by more than 3 standard errors of the "
                        "difference (delta-method s.e. of each group's end-point s.d.)"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
