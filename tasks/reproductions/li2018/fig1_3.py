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
  (``endpoint_sd_gap_{fast,slow}_at_1s``): there the gap does *not* shrink for slow trials
  (1,000 trials, seeds 0/1: fast 3.96/4.01 mm, slow 4.58/4.31 mm), at the movement end it does
  (fast 15.0/15.5 mm, slow 9.6/8.3 mm). The grouping itself puts 10 % of the trials below
  0.45 s and 40 % above 0.6 s at 0.5 m (the paper: "about a quarter" each, which a 0.35-m reach
  gives; the end-point claim holds there too).
"""

from __future__ import annotations

import numpy as np

from ....controllers.infinite_horizon import expected_path
from .. import Claim, reproduction
from .common import (ARM_DISTANCE, DT, ENDPOINT_TIME, F, VISION, Condition, arm_state, durations, end_at_duration,
                     fingerprint, fingerprint_claim, policy, simulate_conditions)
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
    for g, sel in groups.items():
        for suffix, pts in (("", stop), ("_at_1s", end)):
            gsd = {c: float(pts[c][sel[c]].std(ddof=1)) if sel[c].sum() > 2 else float("nan")
                   for c in VISION_CONDITIONS}
            gap = (gsd["initial"] + gsd["none"]) / 2 - (gsd["terminal"] + gsd["full"]) / 2
            metrics[f"endpoint_sd_gap_{g}{suffix}"] = float(gap) if np.isfinite(gap) else None
            for c in VISION_CONDITIONS:
                metrics[f"endpoint_sd_{g}_{c}{suffix}"] = gsd[c] if np.isfinite(gsd[c]) else None
        for c in VISION_CONDITIONS:
            metrics[f"n_{g}_{c}"] = int(sel[c].sum())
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

    # claims. "≈": within 20 % (the paired conditions differ by a few per cent, the pairs
    # two-fold; the s.e. of one s.d. from 1,000 trials is 2.2 %); "<": the better pair's worse
    # member below the worse pair's better member.
    close = lambda a, b: abs(a - b) / max(a, b) < 0.20  # noqa: E731
    good, bad = (sd["terminal"], sd["full"]), (sd["initial"], sd["none"])
    claims = [
        Claim("end-point s.d.: terminal ≈ full < initial ≈ none (Fig. 1b)",
              close(*good) and close(*bad) and max(good) < min(bad),
              "s.d. at 1 s (mm): " + ", ".join(f"{c} {1e3 * sd[c]:.2f}" for c in VISION_CONDITIONS)),
        Claim("the initial/none minus terminal/full gap in end-point s.d. is smaller for slow trials (Fig. 3; "
              "end points at each trial's movement end)",
              metrics["endpoint_sd_gap_slow"] is not None and metrics["endpoint_sd_gap_fast"] is not None
              and metrics["endpoint_sd_gap_slow"] < metrics["endpoint_sd_gap_fast"],
              f"gap fast {_mm(metrics['endpoint_sd_gap_fast'])} mm ({metrics['fraction_fast']:.0%} of trials), "
              f"slow {_mm(metrics['endpoint_sd_gap_slow'])} mm ({metrics['fraction_slow']:.0%} of trials); "
              f"at 1 s instead: fast {_mm(metrics['endpoint_sd_gap_fast_at_1s'])}, "
              f"slow {_mm(metrics['endpoint_sd_gap_slow_at_1s'])} mm (module docstring)"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
