r"""Li et al. 2018, §2.4, Fig. 10: 2-D perpendicular target jumps with the hand invisible, one
policy for the Liu–Todorov point mass (Liu & Todorov 2007).

Choices and findings:

* The plant is the printed Liu–Todorov point mass (SI units, as in
  :func:`~mjofc.models.li2018.point_mass`). With these numbers the expected reach of 0.3 m lasts
  about 13 s (the position gain of L is ≈ 2.4 N/m against a viscosity of 10 N·s/m; even the
  noise-free LQR gain, 10 N/m, gives a 3-s time constant), and the velocity noise G = 1 m/s/√s
  gives single trials an s.d. of ≈ 0.2 m/s, so the 4,000-trial average speed has an s.e. of
  ≈ 3.5 mm/s — as large as the paper's 5 mm/s stopping threshold. The 4,000-trial averages are
  simulated over a 1.5-s window and plotted; the metrics and claims use the *expected* path
  (the average's infinite-trial limit, :func:`mjofc.controllers.infinite_horizon.expected_path`,
  run until the criterion is met); the Monte-Carlo numbers sit beside them (``mc_*``). Nothing
  was retuned. ``--plant mujoco`` simulates the averages on the MJCF point mass
  (``point_mass_2d``, damping 10 N·s/m, muscle τ = 50 ms) in closed loop with the same policy; a
  claim checks them against the expected path in standard errors.
* Why the reach is slow (expected no-jump path, duration by the 0.5-cm/s criterion; each row
  changes only what it names): printed 12.9 s (U in x/y pairs; the other completion of the five
  printed entries also 12.9 s); R / 10 12.8 s (the control-dependent noise Y = 5 — force s.d.
  ≈ 80 % of the command through the 50-ms muscle — dominates the effective effort cost
  R + Y'SY); Y = 0 9.1 s and Y = Z = 0 (plain LQG) 9.7 s (Q/R alone gives a 10-N/m position
  gain against b = 10 N·s/m); Q velocity entries / 100 10.7 s; Q position and velocity entries
  swapped 5.2 s; Q position × 100 2.8 s. None of them has the 100–300-ms jumps land in the
  deceleration phase, which the "more irregular speed" of Fig. 10b needs (the mean speed peaks
  at ≈ 0.4 s and stays single-peaked in every row). The printed point-mass numbers cannot be
  the ones behind Fig. 10; Liu & Todorov (2007), the source of the plant, is not available here
  to check them against.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from ....controllers.infinite_horizon import expected_path
from ...analysis import submovements as sm
from .. import Claim, reproduction
from .common import (DT, HOLD, PEAK_HEIGHT, PEAK_PROMINENCE, VISION, Condition, fingerprint, fingerprint_claim,
                     ordered, policy, simulate_conditions)
from .figures import plot_fig10

# --- parameters (Li et al. 2018, §2.4, Fig. 10; Liu & Todorov 2007) --------------------------
PM_DISTANCE = 0.3              # m to the right
PM_JUMP = 0.05                 # m, up (+) or down (−)
PM_JUMP_TIMES = (0.1, 0.2, 0.3)  # s after movement onset
PM_WINDOW = 1.5                # s of Monte-Carlo averages
PM_SPEED_THRESHOLD = 0.005     # m/s on the trial-averaged velocity (Liu & Todorov 2007)
PM_HORIZON = 60.0              # s, longest expected path searched for the criterion
HEADING_MIN_SPEED = 0.10       # heading only where the mean speed is >= 10 % of its peak
MC_SE_BOUND = 5.0              # Monte-Carlo mean vs expected path, in s.e.: 6 conditions × 4
                               # coordinates × 1,500 strongly correlated samples, at most ~1e4
                               # independent ones; P(max |N(0,1)| > 5) over 1e4 is 0.6 % (seed 0,
                               # 200 trials: 3.9 linear, 3.5 MuJoCo)


# --- build -----------------------------------------------------------------------------------
def pm_conditions(duration: float = PM_WINDOW):
    """Hand invisible; the target jumps up or down at each of :data:`PM_JUMP_TIMES`."""
    x0 = (-PM_DISTANCE, 0.0, 0.0, 0.0, 0.0, 0.0)
    gates = ((VISION, 0.0, duration),)
    return [Condition(f"{'up' if s > 0 else 'down'}-{int(round(1e3 * tj))}", x0, duration, gates,
                      ((tj, (0.0, s * PM_JUMP, 0.0, 0.0, 0.0, 0.0)),))
            for s in (1.0, -1.0) for tj in PM_JUMP_TIMES]


# --- measure ---------------------------------------------------------------------------------
def pm_absolute(cond: Condition, X: np.ndarray) -> np.ndarray:
    """Hand position (T, 2) from the start: x (relative to the target) + the target."""
    t = np.arange(X.shape[0]) * DT
    target = np.tile([PM_DISTANCE, 0.0], (t.size, 1))
    for tj, d in cond.jumps:
        target[t >= tj - 1e-12] += np.asarray(d[:2])
    return X[:, :2] + target


def mean_speed_duration(X: np.ndarray) -> float:
    """Liu & Todorov's criterion on a mean path X (T, ≥4): mean speed < 0.5 cm/s for 40 ms (s)."""
    return sm.movement_duration(np.hypot(X[:, 2], X[:, 3]), DT, threshold=PM_SPEED_THRESHOLD, hold=HOLD)


def pm_measures(cond: Condition, X: np.ndarray) -> dict:
    """Duration (mean-speed criterion), lateral end position, largest heading change and
    speed irregularity of a mean path X (T, ≥4) relative to the target."""
    speed = np.hypot(X[:, 2], X[:, 3])
    d = mean_speed_duration(X)
    pos = pm_absolute(cond, X)
    k_end = int(round(d / DT)) if np.isfinite(d) else X.shape[0] - 1
    moving = speed >= HEADING_MIN_SPEED * speed.max()
    heading = np.degrees(np.arctan2(X[:, 3], X[:, 2]))
    vmax = speed.max()
    peaks, _ = find_peaks(speed, height=PEAK_HEIGHT * vmax, prominence=PEAK_PROMINENCE * vmax)
    k = slice(0, k_end + 1)
    return {"duration_ms": 1e3 * d if np.isfinite(d) else None,
            "final_lateral_m": float(pos[k_end, 1]),
            "max_heading_change_deg": float(np.abs(heading[moving]).max()),
            "speed_peaks": int(len(peaks)),
            # total variation of the speed beyond that of one rise and one fall, over twice the
            # peak: 0 for a unimodal profile, > 0 for every extra dip and rise
            "speed_irregularity": float((np.abs(np.diff(speed[k])).sum() - (2 * vmax - speed[0] - speed[k_end]))
                                        / (2 * vmax))}


@reproduction("li2018-fig10", title="2-D perpendicular target jumps, hand invisible, one policy (Fig. 10)",
              source="Li, Mazzoni, Song & Qian 2018, §2.4, Fig. 10 (Liu & Todorov 2007)", trials=4000,
              plants=("linear", "mujoco"))
def fig10(ctx):
    """Point mass, hand invisible; the target 0.3 m to the right jumps 0.05 m up or down at
    100, 200, 300 ms. Averages of ``ctx.trials`` trials over 1.5 s, and the expected paths
    (module docstring: the printed plant moves for about 13 s)."""
    pol = policy("point_mass")
    conds = pm_conditions()
    res = simulate_conditions(pol, conds, ctx.trials, [[ctx.seed, 40, i] for i in range(len(conds))],
                              keep="mean", quick=ctx.quick, plant=ctx.plant)
    # the expected paths, run until the mean-speed criterion is met
    long = [Condition(c.name, c.x0, PM_HORIZON, ((VISION, 0.0, PM_HORIZON),), c.jumps) for c in conds]
    expected = [expected_path(pol, c.x0, c.duration, dt=DT, gates=c.gates, jumps=c.jumps,
                              until=lambda X: np.isfinite(mean_speed_duration(X)))[:, :4] for c in long]

    # measure
    ex = [pm_measures(c, X) for c, X in zip(long, expected)]
    up = [i for i, c in enumerate(conds) if c.name.startswith("up")]
    metrics = {"jump_times_ms": [int(round(1e3 * t)) for t in PM_JUMP_TIMES]}
    for key in ("duration_ms", "final_lateral_m", "max_heading_change_deg", "speed_peaks", "speed_irregularity"):
        metrics[key] = [ex[i][key] for i in up]
    metrics["final_lateral_down_m"] = [ex[i]["final_lateral_m"] for i in range(len(conds)) if i not in up]
    # the Monte-Carlo averages over the window, beside the expected path at the same time
    win = res[0]["mean"].shape[0]
    mc_dur = [mean_speed_duration(res[i]["mean"]) for i in up]
    metrics["mc_duration_ms"] = [1e3 * d if np.isfinite(d) else None for d in mc_dur]
    metrics["mc_lateral_at_window_end_m"] = [float(pm_absolute(conds[i], res[i]["mean"])[-1, 1]) for i in up]
    metrics["expected_lateral_at_window_end_m"] = [float(pm_absolute(conds[i], expected[i])[win - 1, 1]) for i in up]
    metrics["mc_expected_max_deviation_m"] = float(max(
        np.abs(r["mean"][:, :2] - X[:win, :2]).max() for r, X in zip(res, expected)))
    # the same in standard errors of the trial mean (position and velocity, every time point)
    metrics["mc_expected_max_deviation_se"] = float(max(
        (np.abs(r["mean"][1:] - X[1:win]) / (r["sd"][1:] / np.sqrt(ctx.trials))).max() for r, X in zip(res, expected)))
    metrics["plant"] = ctx.plant
    metrics["window_s"] = PM_WINDOW
    metrics["policy_fingerprint"] = fingerprint(pol)
    metrics["policy_position_gain"] = float(pol.L[0, 0])

    # plot
    paths = [(pm_absolute(c, r["mean"]), pm_absolute(c, X)) for c, r, X in zip(conds, res, expected)]
    plot_fig10(ctx, conds, res, expected, ex, paths, jump_times=PM_JUMP_TIMES, distance=PM_DISTANCE,
               jump=PM_JUMP, window=PM_WINDOW)

    # claims
    dur = metrics["duration_ms"]
    claims = [
        Claim("sharper turns for later jumps (largest heading change of the mean path grows with jump time)",
              ordered(metrics["max_heading_change_deg"]),
              "expected path (deg): " + ", ".join(f"{x:.2f}" for x in metrics["max_heading_change_deg"])),
        Claim("more irregular mean speed for later jumps (irregularity index grows with jump time)",
              ordered(metrics["speed_irregularity"]),
              "expected path: " + ", ".join(f"{x:.3f}" for x in metrics["speed_irregularity"])
              + f"; speed peaks {metrics['speed_peaks']}"),
        Claim("longer durations for later jumps (mean speed < 0.5 cm/s for 40 ms)",
              None not in dur and ordered(dur),
              "expected path (ms): " + ", ".join("n/a" if x is None else f"{x:.0f}" for x in dur)
              + f" (the printed plant's reach lasts this long; module docstring); the {PM_WINDOW}-s averages "
              f"reach the criterion: {metrics['mc_duration_ms']}"),
        Claim("the average paths end at the jumped targets (lateral end within 20 % of the jump)",
              all(abs(abs(x) - PM_JUMP) < 0.2 * PM_JUMP for x in metrics["final_lateral_m"] + metrics["final_lateral_down_m"]),
              "expected lateral end (m): " + ", ".join(f"{x:+.4f}" for x in metrics["final_lateral_m"] + metrics["final_lateral_down_m"])),
        Claim(f"the {ctx.plant} plant's {ctx.trials}-trial averages follow the expected path "
              f"(every position and velocity within {MC_SE_BOUND:g} s.e. over the {PM_WINDOW}-s window)",
              metrics["mc_expected_max_deviation_se"] < MC_SE_BOUND,
              f"largest deviation {metrics['mc_expected_max_deviation_se']:.2f} s.e. "
              f"({100 * metrics['mc_expected_max_deviation_m']:.2f} cm in position)"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
