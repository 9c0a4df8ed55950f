r"""Li, Mazzoni, Song & Qian 2018: one fixed infinite-horizon policy (K, L) for every condition.

The point of the paper is literal here: :func:`policy` solves eqs 2.10–2.13 once per plant
(cached) and every condition of every reproduction is simulated with that same object
(``run_map`` ships it to worker processes; in-process runs pass the very object, which
:data:`POLICY_LOG` records). Each reproduction reports the policy's fingerprint and a claim
that one (K, L) drove all of its conditions.

Parameters (paper, appendix; plants from :mod:`mjofc.models.li2018`): dt = 1 ms (Euler);
single-joint arm, hand position = 0.35 m · θ; modality 0 vision (τ = 100 ms), 1 proprioception
(τ = 50 ms); "hand invisible" = K_vision = 0 (§2.1); a target jump of +Δ is x ← x − Δ.

Choices (the paper leaves them open; all stated in metrics.json as well):

* Figs 1–3 distance: 0.5 m. The text prints no distance for Fig. 1; 0.5 m is the paper's
  single-joint reach everywhere it is printed (Figs 4–6: "initially 0.5 m away"). The text says
  the fast (< 0.45 s) and slow (> 0.6 s) groups were "about a quarter" of the trials each; the
  fractions obtained are reported (``fraction_fast``, ``fraction_slow``), not tuned.
* "Vision in the initial/terminal half of the path" is a time gate: the time at which the
  expected full-vision hand path (the mean of the simulated process, :func:`expected_path`;
  the 1,000-trial mean crosses within a millisecond of it) has covered half the distance.
* Duration (single trials, Figs 3, 4–5, 9): first time after movement onset at which the hand
  speed stays below 0.05 m/s for 40 ms — the start of that quiet window
  (:func:`mjofc.tasks.analysis.submovements.movement_duration`). Trials that never settle in the window
  count as slower than the window (duration = +inf).
* Fig. 3 end points: each trial's hand position at its own movement end (the duration above),
  the end point of a pointing movement as Beaubaton & Hay measured it; the issue prints 1 s only
  for Fig. 1b's ``endpoint_sd_{condition}``. Trials that never settle use the window's last
  sample. The same groups at 1 s are reported beside them (``endpoint_sd_gap_{fast,slow}_at_1s``):
  there the gap does *not* shrink for slow trials (1,000 trials, seeds 0/1: fast 3.96/4.01 mm,
  slow 4.58/4.31 mm), at the movement end it does (fast 15.0/15.5 mm, slow 9.6/8.3 mm). The
  grouping itself puts 10 % of the trials below 0.45 s and 40 % above 0.6 s at 0.5 m (the paper:
  "about a quarter" each, which a 0.35-m reach gives; the end-point claim holds there too).
* Figs 4–5 no-jump rows: the target at the final distance, 0.6 m (Fig. 4 caption: "the
  no-jump condition with a distance of 0.6 m"; Fig. 5 "identical format": 0.4 m).
* Mean-velocity peaks: local maxima of the mean velocity above 5 % of its peak with a
  prominence of at least 1 % of the peak (a guard against Monte-Carlo wiggles: the s.e. of the
  1,000-trial mean velocity is < 0.3 % of the peak). A *plateau* ("shoulder") is a local
  maximum of the mean acceleration while the hand still decelerates (a < 0, before the velocity
  first returns to zero), with a prominence of at least 5 % of the peak deceleration.
* Fig. 6: the 50-ms blind window (both modalities off) is 0–50 ms (movement starts at t = 0);
  the target jumps 0.05 m away from the hand at its midpoint, 25 ms.
* Figs 7–9: the trials of Fig. 4 (far jumps, same seeds); each single-trial velocity profile
  is fitted on [0, duration + 40 ms] (the whole window if it never settles), sampled every
  5 ms (the pulses last ≥ 50 ms; on 150 trials the counts equal those of 1-ms sampling), see
  :mod:`mjofc.tasks.analysis.submovements` for the fitter and the variance-explained definition.
  "All velocity profiles we tried … produced multiple submovements" is read through Fig. 8,
  1,000-trial histograms: a one-pulse bin of 0.5 % (5 trials) would not show in them, so the
  claim allows at most that per condition; the counts are reported (default run: 2, 0, 0, 1, 0
  of 1,000 — smooth no-jump or early-jump trials whose single minimum-jerk pulse reaches 99 %).
* Fig. 10: the printed Liu–Todorov point mass (SI units, as in :func:`~mjofc.models.li2018.point_mass`).
  With these numbers the expected reach of 0.3 m lasts about 13 s (the position gain of L is
  ≈ 2.4 N/m against a viscosity of 10 N·s/m; even the noise-free LQR gain, 10 N/m, gives a
  3-s time constant), and the velocity noise G = 1 m/s/√s gives single trials an s.d. of
  ≈ 0.2 m/s, so the 4,000-trial average speed has an s.e. of ≈ 3.5 mm/s — as large as the
  paper's 5 mm/s stopping threshold. The 4,000-trial averages are simulated over a 1.5-s window
  and plotted; the metrics and claims use the *expected* path (the average's infinite-trial
  limit, :func:`expected_path`, run until the criterion is met); the Monte-Carlo numbers sit
  beside them (``mc_*``). Nothing was retuned. ``--plant mujoco`` simulates the averages on
  the MJCF point mass (``point_mass_2d``, damping 10 N·s/m, muscle τ = 50 ms) in closed loop
  with the same policy; a claim checks them against the expected path in standard errors.

  Why the reach is slow (expected no-jump path, duration by the 0.5-cm/s criterion; measured in
  session 2, each row changes only what it names): printed 12.9 s (U in x/y pairs; the other
  completion of the five printed entries also 12.9 s); R / 10 12.8 s (the control-dependent
  noise Y = 5 — force s.d. ≈ 80 % of the command through the 50-ms muscle — dominates the
  effective effort cost R + Y'SY); Y = 0 9.1 s and Y = Z = 0 (plain LQG) 9.7 s (Q/R alone gives
  a 10-N/m position gain against b = 10 N·s/m); Q velocity entries / 100 10.7 s; Q position and
  velocity entries swapped 5.2 s; Q position × 100 2.8 s. None of them has the 100–300-ms jumps
  land in the deceleration phase, which the "more irregular speed" of Fig. 10b needs (the mean
  speed peaks at ≈ 0.4 s and stays single-peaked in every row). The printed point-mass numbers
  cannot be the ones behind Fig. 10; Liu & Todorov (2007), the source of the plant, is not
  available here to check them against.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import find_peaks

from ...controllers.infinite_horizon import InfiniteHorizonPolicy, simulate_sde, solve_infinite_horizon
from ...controllers.infinite_horizon import expected_path as ih_expected_path
from ..sim.li_mujoco import run_li_mujoco
from ...models import li2018 as li
from ..analysis import submovements as sm
from ..outputs.executor import run_map
from . import Claim, reproduction

# --- parameters (Li et al. 2018; choices in the module docstring) ---------------------------
DT = 1e-3                      # s, Euler step (appendix)
F = li.FOREARM                 # m per rad: hand position = F·θ
VISION, PROPRIO = li.VISION, li.PROPRIOCEPTION
CHUNK = 500                    # trials per simulate_sde call (memory)

ARM_DISTANCE = 0.5             # m, single-joint reach (Figs 1–6)
FIG1_WINDOW = 1.2              # s simulated (end points at 1 s, durations need > 1 s)
ENDPOINT_TIME = 1.0            # s, Fig. 1b
SPEED_THRESHOLD = 0.05         # m/s, single-trial duration criterion (§2.1)
HOLD = 0.040                   # s
FAST_MAX, SLOW_MIN = 0.45, 0.6  # s, Fig. 3 groups
N_SAMPLES = 20                 # sample trials drawn in Fig. 1

JUMP = 0.1                     # m, Figs 4–5
JUMP_TIMES = (0.1, 0.2, 0.3, 0.4)  # s
FIG45_WINDOW = 1.5             # s
PEAK_HEIGHT = 0.05             # local maxima above 5 % of the peak
PEAK_PROMINENCE = 0.01         # ... standing out by 1 % of the peak
SHOULDER_PROMINENCE = 0.05     # plateau: acceleration bump of 5 % of the peak deceleration

FIG6_JUMP = 0.05               # m, away from the hand
BLIND = (0.0, 0.05)            # s, both modalities off; the jump at the midpoint
FIG6_WINDOW = 1.2

VAF = 0.99                     # variance explained by the decomposition (§2.3)
ONE_PULSE_MAX = 0.005          # Fig. 8: a one-pulse bin below 0.5 % does not show (module doc)
SPEED_GROUPS = (0.5, 0.6)      # s: fast < 0.5 ≤ medium ≤ 0.6 < slow (Fig. 9)
FIT_CHUNK = 50                 # trials per decomposition job
FIT_STEP = 5                   # fit on every 5th sample (5 ms; pulses last >= 50 ms)

PM_DISTANCE = 0.3              # m to the right (Fig. 10)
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

POLICY_LOG: list = []          # (condition, id(policy), fingerprint) per in-process simulation


# --- build and solve (once per plant) -------------------------------------------------------
@lru_cache(maxsize=None)
def policy(plant: str) -> InfiniteHorizonPolicy:
    """The single optimal (K, L) of ``"arm"`` (single-joint arm) or ``"point_mass"`` — solved
    once per process and reused by every condition."""
    plants = {"arm": li.single_joint_arm, "point_mass": li.point_mass}
    if plant not in plants:
        raise ValueError(f"plant must be one of {sorted(plants)}; got {plant!r}")
    return solve_infinite_horizon(**plants[plant]())


def fingerprint(pol: InfiniteHorizonPolicy) -> str:
    """A short hash of K and L: equal for the same policy, whichever process holds it."""
    return hashlib.sha1(np.ascontiguousarray(pol.K).tobytes() + np.ascontiguousarray(pol.L).tobytes()).hexdigest()[:16]


@dataclass(frozen=True)
class Condition:
    """One experimental condition: initial plant state (relative to the target), window,
    sensory gates (modality, start, end) and target jumps (time, delta)."""

    name: str
    x0: tuple
    duration: float
    gates: tuple = ()
    jumps: tuple = ()


def arm_state(position_m: float, n: int = 4) -> tuple:
    """A plant state at rest with the hand ``position_m`` along the path from the target."""
    x = np.zeros(n)
    x[0] = position_m / F
    return tuple(x)


def arm_jump(time: float, delta_m: float) -> tuple:
    """The target moves ``delta_m`` farther along the path (x ← x − Δ) at ``time``."""
    return (time, arm_state(delta_m))


# --- simulate --------------------------------------------------------------------------------
def _simulate_condition(args):
    """Trials of one condition (module level: picklable). ``keep="arm"``: hand error
    e = F·θ (hand − target, m) and velocity F·θ̇ (trials, T+1); ``"mean"``: the trial mean of
    the plant's first four entries (T+1, 4)."""
    pol, cond, trials, seed, keep, plant = args
    POLICY_LOG.append((cond.name, id(pol), fingerprint(pol)))
    gates = [tuple(g) for g in cond.gates]
    jumps = [(t, np.asarray(d, float)) for t, d in cond.jumps]
    e, v, total, squares = [], [], 0.0, 0.0
    for c, a in enumerate(range(0, trials, CHUNK)):
        b = min(trials, a + CHUNK)
        rng = np.random.default_rng([*seed, c])
        if plant == "mujoco":  # the same policy on the MJCF plant in closed loop (tasks/li_mujoco)
            from ..sim.li_mujoco import point_mass_plant, single_joint_plant
            body = single_joint_plant() if keep == "arm" else point_mass_plant()
            tr = run_li_mujoco(pol, body, np.asarray(cond.x0, float), cond.duration, b - a, rng,
                               gates=gates, jumps=jumps)
        else:
            tr = simulate_sde(pol, np.asarray(cond.x0, float), cond.duration, b - a, rng, dt=DT,
                              gates=gates, jumps=jumps)
        if keep == "arm":
            e.append(F * tr.x[:, :, 0])
            v.append(F * tr.x[:, :, 1])
        else:
            total = total + tr.x[:, :, :4].sum(0)
            squares = squares + (tr.x[:, :, :4] ** 2).sum(0)
        del tr
    out = {"fingerprint": fingerprint(pol), "name": cond.name}
    if keep == "arm":
        out.update(e=np.concatenate(e), v=np.concatenate(v))
    else:
        mean = total / trials
        out.update(mean=mean, sd=np.sqrt(np.maximum(squares / trials - mean ** 2, 0.0) * trials / (trials - 1)))
    return out


def simulate_conditions(pol, conds, trials: int, seeds, *, keep: str = "arm", quick: bool = False,
                        plant: str = "linear") -> list:
    """Every condition with the same policy object, in parallel unless ``quick``; ``plant``:
    "linear" (Euler–Maruyama of eqs 2.5–2.8) or "mujoco" (the MJCF plant in closed loop)."""
    jobs = [(pol, c, trials, s, keep, plant) for c, s in zip(conds, seeds)]
    return run_map(_simulate_condition, jobs, label="li2018", processes=1 if quick else None)


def expected_path(pol, cond: Condition, *, until=None) -> np.ndarray:
    """E[x*] (T+1, N*) of the condition: :func:`mjofc.controllers.infinite_horizon.expected_path`
    (the infinite-trial mean of the simulation) with its start, gates and jumps."""
    return ih_expected_path(pol, cond.x0, cond.duration, dt=DT, gates=cond.gates, jumps=cond.jumps, until=until)


def _fingerprint_claim(fps) -> Claim:
    fps = sorted(set(fps))
    return Claim("one policy (K, L), solved once, drives every condition", len(fps) == 1,
                 f"{len(fps)} distinct (K, L) fingerprint(s): {', '.join(fps)}")


# --- measure ---------------------------------------------------------------------------------
def durations(speed: np.ndarray, threshold: float = SPEED_THRESHOLD) -> np.ndarray:
    """Single-trial durations (s); trials that never settle are +inf (slower than the window)."""
    d = sm.movement_durations(speed, DT, threshold=threshold, hold=HOLD)
    d[np.isnan(d)] = np.inf
    return d


def end_at_duration(e: np.ndarray, dur: np.ndarray) -> np.ndarray:
    """Each trial's value of ``e`` (trials, T+1) at its own duration (s); the last sample for
    trials that never settle (duration = +inf)."""
    last = e.shape[1] - 1
    k = np.full(dur.shape, last)
    fin = np.isfinite(dur)
    k[fin] = np.minimum(np.round(dur[fin] / DT).astype(int), last)
    return e[np.arange(e.shape[0]), k]


def velocity_features(v: np.ndarray) -> dict:
    """Peaks and plateaus (shoulders) of a mean velocity profile (module docstring)."""
    vmax = float(v.max())
    peaks, _ = find_peaks(v, height=PEAK_HEIGHT * vmax, prominence=PEAK_PROMINENCE * vmax)
    a = np.gradient(v, DT)
    main = int(np.argmax(v))
    back = np.flatnonzero(v[main:] <= 0)
    end = main + (int(back[0]) if back.size else v.size - main)
    decel = max(-float(a[main:end].min()), 1e-12) if end > main else 1e-12
    bumps, _ = find_peaks(a[main:end], prominence=SHOULDER_PROMINENCE * decel)
    shoulders = [int(main + b) for b in bumps if a[main + b] < 0]
    return {"peaks": [int(p) for p in peaks], "shoulders": shoulders, "peak_velocity": vmax}


def _ordered(xs) -> bool:
    return all(a < b for a, b in zip(xs, xs[1:]))


# --- Figs 1–3 --------------------------------------------------------------------------------
VISION_CONDITIONS = ("full", "none", "initial", "terminal")


def vision_conditions(half_time: float):
    x0 = arm_state(-ARM_DISTANCE)
    T = FIG1_WINDOW
    gates = {"full": (), "none": ((VISION, 0.0, T),), "initial": ((VISION, half_time, T),),
             "terminal": ((VISION, 0.0, half_time),)}
    return [Condition(c, x0, T, gates[c]) for c in VISION_CONDITIONS]


def half_path_time(pol) -> float:
    """When the expected full-vision hand path has covered half the distance (s)."""
    X = expected_path(pol, Condition("full", arm_state(-ARM_DISTANCE), FIG1_WINDOW))
    return float(np.flatnonzero(F * X[:, 0] >= -ARM_DISTANCE / 2)[0] * DT)


@reproduction("li2018-fig1-3", title="Initial vs terminal vision with one policy (Figs 1–3)",
              source="Li, Mazzoni, Song & Qian 2018, §2.1, Figs 1–3 (Beaubaton & Hay 1986)", trials=1000, plants=("linear", "mujoco"))
def fig1_3(ctx):
    """Four vision conditions (full, none, initial half, terminal half), end points at 1 s,
    s.d. against time, and fast (< 0.45 s) versus slow (> 0.6 s) trials. Figs 1–3 are one
    reproduction: they share one simulation."""
    pol = policy("arm")
    half = half_path_time(pol)
    conds = vision_conditions(half)
    res = simulate_conditions(pol, conds, ctx.trials, [[ctx.seed, 10, i] for i in range(4)], quick=ctx.quick, plant=ctx.plant)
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
    _plot_fig1(ctx, data, t, end, half)
    _plot_fig2(ctx, t, sd_t, half)
    _plot_fig3(ctx, stop, end, groups)

    # "≈": within 20 % (the paired conditions differ by a few per cent, the pairs two-fold; the
    # s.e. of one s.d. from 1,000 trials is 2.2 %); "<": the better pair's worse member below
    # the worse pair's better member.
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
        _fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims


def _mm(x):
    return "n/a" if x is None else f"{1e3 * x:.2f}"


def _shade_invisible(ax, gates, T):
    for s, a, b in gates:
        if s == VISION:
            ax.axvspan(a, min(b, T), color="0.88", zorder=0)


def _plot_fig1(ctx, data, t, end, half):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 5, figsize=(17, 3.8), gridspec_kw={"width_ratios": [1, 1, 1, 1, 1.1]})
    conds = {c.name: c for c in vision_conditions(half)}
    k = t <= ENDPOINT_TIME
    for ax, c in zip(axes, VISION_CONDITIONS):
        pos = ARM_DISTANCE + data[c]["e"][:, k]
        _shade_invisible(ax, conds[c].gates, ENDPOINT_TIME)
        ax.plot(t[k], pos[:N_SAMPLES].T, color="0.35", lw=0.5)
        ax.plot(t[k], pos.mean(0), "r-", lw=2)
        for q in (5, 95):
            ax.plot(t[k], np.percentile(pos, q, axis=0), "r--", lw=1)
        ax.set_title(c.capitalize())
        ax.set_xlabel("time (s)")
        ax.set_xlim(0, ENDPOINT_TIME)
    axes[0].set_ylabel("hand position (m)")
    axes[4].boxplot([ARM_DISTANCE + end[c] for c in VISION_CONDITIONS], tick_labels=[c.capitalize() for c in VISION_CONDITIONS],
                    sym="r+", medianprops={"color": "r"}, boxprops={"color": "b"})
    axes[4].set_ylabel("end-point position at 1 s (m)")
    fig.suptitle(f"Fig. 1: four vision conditions, one policy ({data['full']['e'].shape[0]} trials; "
                 f"half path at {1e3 * half:.0f} ms; gray: hand invisible)")
    ctx.save_figure(fig, "fig1")


def _plot_fig2(ctx, t, sd_t, half):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = {"full": "tab:blue", "terminal": "tab:orange", "none": "gold", "initial": "tab:purple"}
    for c in ("full", "terminal", "none", "initial"):
        ax.plot(t, 1e2 * sd_t[c], color=colors[c], label=c.capitalize())
    ax.axvline(half, color="0.5", ls=":", lw=1)
    ax.set_xlim(0, ENDPOINT_TIME)
    ax.set_xlabel("time (s)"), ax.set_ylabel("s.d. of hand position (cm)")
    ax.legend()
    ax.set_title("Fig. 2: positional s.d. against time (dotted: half path)")
    ctx.save_figure(fig, "fig2")


def _plot_fig3(ctx, stop, end, groups):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharey=True)
    for row, (g, title) in enumerate((("fast", f"fast trials (< {FAST_MAX} s)"),
                                      ("slow", f"slow trials (> {SLOW_MIN} s)"))):
        for col, (pts, when) in enumerate(((stop, "at the movement end"), (end, "at 1 s"))):
            ax = axes[row, col]
            vals = [1e2 * pts[c][groups[g][c]] for c in VISION_CONDITIONS]
            ax.boxplot(vals, tick_labels=[f"{c.capitalize()}\n(n={len(x)})" for c, x in zip(VISION_CONDITIONS, vals)],
                       sym="r+", medianprops={"color": "r"}, boxprops={"color": "b"})
            sds = ", ".join(f"{1e3 * np.std(x / 1e2, ddof=1):.1f}" for x in vals)
            ax.set_title(f"{title}, {when}\ns.d. (mm): {sds}", fontsize=9)
            if col == 0:
                ax.set_ylabel("end-point error (cm)")
    fig.suptitle("Fig. 3: end-point accuracy, fast versus slow trials. Left (the claim): at each trial's movement "
                 "end, the gap shrinks for slow trials;\nright: at 1 s it does not")
    fig.tight_layout()
    ctx.save_figure(fig, "fig3")


# --- Figs 4–5 --------------------------------------------------------------------------------
DIRECTIONS = {"far": 1.0, "near": -1.0}


def jump_conditions(direction: str):
    """No jump (target at the final distance, Fig. 4 caption) then jumps at 0.1 … 0.4 s."""
    s = DIRECTIONS[direction]
    conds = [Condition(f"{direction}-nojump", arm_state(-(ARM_DISTANCE + s * JUMP)), FIG45_WINDOW)]
    conds += [Condition(f"{direction}-{tj:.1f}", arm_state(-ARM_DISTANCE), FIG45_WINDOW, (), (arm_jump(tj, s * JUMP),))
              for tj in JUMP_TIMES]
    return conds


def _jump_seeds(ctx, direction):
    return [[ctx.seed, 20 + int(DIRECTIONS[direction] > 0), i] for i in range(1 + len(JUMP_TIMES))]


def target_position(cond: Condition, t: np.ndarray, start_distance: float) -> np.ndarray:
    """Target position along the path (m) from the hand's start, over time."""
    target = np.full(t.shape, start_distance)
    for tj, d in cond.jumps:
        target = target + F * d[0] * (t >= tj - 1e-12)
    return target


@reproduction("li2018-fig4-5", title="Target jumps farther/nearer at 0.1–0.4 s, one policy (Figs 4–5)",
              source="Li, Mazzoni, Song & Qian 2018, §2.2, Figs 4–5", trials=1000, plants=("linear", "mujoco"))
def fig4_5(ctx):
    """A target 0.5 m away jumps 0.1 m farther (Fig. 4) or nearer (Fig. 5) at 0.1–0.4 s."""
    pol = policy("arm")
    metrics = {"jump_times_s": [0.0, *JUMP_TIMES]}
    fps = []
    for direction in DIRECTIONS:
        conds = jump_conditions(direction)
        res = simulate_conditions(pol, conds, ctx.trials, _jump_seeds(ctx, direction), quick=ctx.quick, plant=ctx.plant)
        fps += [r["fingerprint"] for r in res]
        f = [velocity_features(r["v"].mean(0)) for r in res]
        d = [durations(np.abs(r["v"])) for r in res]
        metrics[f"mean_duration_s_{direction}"] = [float(np.mean(x[np.isfinite(x)])) for x in d]
        metrics[f"unsettled_trials_{direction}"] = [int(np.isinf(x).sum()) for x in d]
        metrics[f"mean_velocity_peaks_{direction}"] = [len(x["peaks"]) for x in f]
        metrics[f"mean_velocity_plateaus_{direction}"] = [len(x["shoulders"]) for x in f]
        metrics[f"peak_mean_velocity_{direction}"] = [x["peak_velocity"] for x in f]
        _plot_jumps(ctx, direction, conds, res)
    metrics["nojump_distance_m"] = {d: ARM_DISTANCE + s * JUMP for d, s in DIRECTIONS.items()}
    metrics["policy_fingerprint"] = fingerprint(pol)

    def irregular(direction, i):
        return metrics[f"mean_velocity_peaks_{direction}"][i] >= 2 or metrics[f"mean_velocity_plateaus_{direction}"][i] >= 1

    late = [JUMP_TIMES.index(0.3) + 1, JUMP_TIMES.index(0.4) + 1]
    early = JUMP_TIMES.index(0.1) + 1
    detail = "; ".join(f"{d}: peaks {metrics[f'mean_velocity_peaks_{d}']}, plateaus {metrics[f'mean_velocity_plateaus_{d}']}"
                       for d in DIRECTIONS) + " (no jump, 0.1 … 0.4 s)"
    dur_detail = "; ".join(f"{d}: " + ", ".join(f"{x:.3f}" for x in metrics[f"mean_duration_s_{d}"]) for d in DIRECTIONS)
    claims = [
        Claim("an early jump (0.1 s) keeps a single smooth peak in the mean velocity",
              all(metrics[f"mean_velocity_peaks_{d}"][i] == 1 and metrics[f"mean_velocity_plateaus_{d}"][i] == 0
                  for d in DIRECTIONS for i in (0, early)), detail),
        *[Claim(f"late {d} jumps (0.3, 0.4 s) show a plateau or a second peak",
                all(irregular(d, i) for i in late), detail) for d in DIRECTIONS],
        Claim("late jumps (0.3, 0.4 s) take longer than no jump and an early (0.1 s) jump",
              all(min(metrics[f"mean_duration_s_{d}"][i] for i in late) >
                  max(metrics[f"mean_duration_s_{d}"][0], metrics[f"mean_duration_s_{d}"][early]) for d in DIRECTIONS),
              "mean durations (s), no jump, 0.1 … 0.4: " + dur_detail),
        _fingerprint_claim(fps),
    ]
    return metrics, claims


def _plot_jumps(ctx, direction, conds, res):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(conds), 2, figsize=(10, 2.2 * len(conds)), sharex=True)
    for row, (c, r) in enumerate(zip(conds, res)):
        t = np.arange(r["e"].shape[1]) * DT
        start = -F * c.x0[0]
        target = target_position(c, t, start)
        pos = target + r["e"]
        ax0, ax1 = axes[row]
        ax0.plot(t, pos[:N_SAMPLES].T, color="0.6", lw=0.4)
        ax0.plot(t, pos.mean(0), "b-", lw=1.8)
        ax0.plot(t, target, "g-", lw=1.5)
        ax1.plot(t, r["v"][:N_SAMPLES].T, color="0.6", lw=0.4)
        ax1.plot(t, r["v"].mean(0), "b-", lw=1.8)
        for tj, _ in c.jumps:
            ax1.axvline(tj, color="g", ls="--")
        label = "no jump" if not c.jumps else f"jump at {c.jumps[0][0]:.1f} s"
        ax0.set_ylabel(f"{label}\nposition (m)")
        ax1.set_ylabel("velocity (m/s)")
    axes[-1, 0].set_xlabel("time (s)"), axes[-1, 1].set_xlabel("time (s)")
    fig_no = 4 if direction == "far" else 5
    end = ARM_DISTANCE + DIRECTIONS[direction] * JUMP
    fig.suptitle(f"Fig. {fig_no}: target 0.5 m away jumps to {end:.1f} m ({res[0]['e'].shape[0]} trials; same K, L)")
    ctx.save_figure(fig, f"fig{fig_no}")


# --- Fig. 6 ----------------------------------------------------------------------------------
def blind_conditions():
    x0 = arm_state(-ARM_DISTANCE)
    gates = ((VISION, 0.0, FIG6_WINDOW), (PROPRIO, *BLIND))
    mid = (BLIND[0] + BLIND[1]) / 2
    return [Condition("nojump", x0, FIG6_WINDOW, gates),
            Condition("jump", x0, FIG6_WINDOW, gates, (arm_jump(mid, FIG6_JUMP),))]


@reproduction("li2018-fig6", title="Undetected target jump with the hand invisible (Fig. 6)",
              source="Li, Mazzoni, Song & Qian 2018, §2.2, Fig. 6 (Goodale et al. 1986)", trials=1000, plants=("linear", "mujoco"))
def fig6(ctx):
    """Hand invisible throughout (K_vision = 0); both modalities off for 0–50 ms, during which
    the target jumps 0.05 m away (at 25 ms); jump versus no jump."""
    pol = policy("arm")
    conds = blind_conditions()
    res = simulate_conditions(pol, conds, ctx.trials, [[ctx.seed, 30, i] for i in range(2)], quick=ctx.quick, plant=ctx.plant)
    k_end = int(round(ENDPOINT_TIME / DT))
    metrics = {}
    mv = {}
    for c, r in zip(conds, res):
        e_end = r["e"][:, k_end]
        d = durations(np.abs(r["v"]))
        mv[c.name] = r["v"].mean(0)
        f = velocity_features(mv[c.name])
        metrics[f"final_error_{c.name}_m"] = float(np.mean(np.abs(e_end)))
        metrics[f"final_bias_{c.name}_m"] = float(e_end.mean())
        metrics[f"duration_{c.name}_s"] = float(np.mean(d[np.isfinite(d)]))
        metrics[f"peak_velocity_{c.name}"] = f["peak_velocity"]
        metrics[f"velocity_peaks_{c.name}"] = len(f["peaks"])
    metrics["velocity_profile_correlation"] = float(np.corrcoef(mv["jump"], mv["nojump"])[0, 1])
    metrics["policy_fingerprint"] = fingerprint(pol)
    _plot_fig6(ctx, conds, res)
    dd = abs(metrics["duration_jump_s"] - metrics["duration_nojump_s"]) / metrics["duration_nojump_s"]
    claims = [
        # corrected: the mean end point lies within 10 % of the jump of the new target, and the
        # end-point error is no larger than 1.25× that without a jump (s.e. ≈ 2–3 % at 1,000 trials)
        Claim("the undetected jump is corrected",
              abs(metrics["final_bias_jump_m"]) < 0.1 * FIG6_JUMP
              and metrics["final_error_jump_m"] < 1.25 * metrics["final_error_nojump_m"],
              f"mean end point {1e3 * metrics['final_bias_jump_m']:+.2f} mm from the new target (jump "
              f"{1e3 * FIG6_JUMP:.0f} mm); mean |error| {1e3 * metrics['final_error_jump_m']:.2f} vs "
              f"{1e3 * metrics['final_error_nojump_m']:.2f} mm without a jump"),
        # similar: durations within 10 %, velocity profiles correlated > 0.95, one peak each
        Claim("kinematics with and without the jump stay similar",
              dd < 0.10 and metrics["velocity_profile_correlation"] > 0.95
              and metrics["velocity_peaks_jump"] == metrics["velocity_peaks_nojump"] == 1,
              f"durations {metrics['duration_jump_s']:.3f} vs {metrics['duration_nojump_s']:.3f} s; "
              f"velocity correlation {metrics['velocity_profile_correlation']:.3f}; peaks "
              f"{metrics['velocity_peaks_jump']}/{metrics['velocity_peaks_nojump']}"),
        _fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims


def _plot_fig6(ctx, conds, res):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(10, 5.5), sharex=True)
    for row, (c, r) in enumerate(zip(conds, res)):
        t = np.arange(r["e"].shape[1]) * DT
        target = target_position(c, t, ARM_DISTANCE)
        pos = target + r["e"]
        ax0, ax1 = axes[row]
        ax0.plot(t, pos[:N_SAMPLES].T, color="0.6", lw=0.4)
        ax0.plot(t, pos.mean(0), "b-", lw=1.8)
        ax0.plot(t, target, "g-")
        ax1.plot(t, r["v"][:N_SAMPLES].T, color="0.6", lw=0.4)
        ax1.plot(t, r["v"].mean(0), "b-", lw=1.8)
        for ax in (ax0, ax1):
            for b in BLIND:
                ax.axvline(b, color="k", ls=":", lw=1)
        ax0.set_ylabel(f"{c.name}\nposition (m)")
        ax1.set_ylabel("velocity (m/s)")
    axes[1, 0].set_xlabel("time (s)"), axes[1, 1].set_xlabel("time (s)")
    fig.suptitle("Fig. 6: jump of 0.05 m inside a 50-ms blind window, hand invisible")
    ctx.save_figure(fig, "fig6")


# --- Figs 7–9 --------------------------------------------------------------------------------
def _decompose_chunk(args):
    """Decompose the velocity profiles of a chunk of trials (module level: picklable)."""
    vs, ends = args
    out = []
    for v, end in zip(vs, ends):
        t = np.arange(end) * DT
        d = sm.decompose(t[::FIT_STEP], v[:end:FIT_STEP], criterion=VAF)
        out.append((d.n, d.vaf, d.params))
    return out


def decompose_trials(v: np.ndarray, quick: bool = False) -> list:
    """(n, vaf, params) per trial; fitting window [0, duration + hold] (module docstring)."""
    d = durations(np.abs(v))
    T = v.shape[1]
    ends = [T if not np.isfinite(x) else min(T, int(round((x + HOLD) / DT)) + 1) for x in d]
    jobs = [(v[a:a + FIT_CHUNK], ends[a:a + FIT_CHUNK]) for a in range(0, len(v), FIT_CHUNK)]
    res = run_map(_decompose_chunk, jobs, label="submovements", processes=1 if quick else None)
    return [x for chunk in res for x in chunk], d


@reproduction("li2018-fig7-9", title="Submovement decomposition of single-policy velocity profiles (Figs 7–9)",
              source="Li, Mazzoni, Song & Qian 2018, §2.3, Figs 7–9 (Lee, Port & Georgopoulos 1997)", trials=1000, plants=("linear", "mujoco"))
def fig7_9(ctx):
    """Minimum-jerk submovements fitted to 99 % variance explained on the single trials of
    Fig. 4 (far jumps, no jump first); no-jump trials split into fast/medium/slow."""
    pol = policy("arm")
    conds = jump_conditions("far")
    res = simulate_conditions(pol, conds, ctx.trials, _jump_seeds(ctx, "far"), quick=ctx.quick, plant=ctx.plant)
    fits, durs = [], []
    for r in res:
        f, d = decompose_trials(r["v"], ctx.quick)
        fits.append(f)
        durs.append(d)
    counts = [np.array([f[0] for f in fc]) for fc in fits]
    d0 = durs[0]
    groups = {"fast": d0 < SPEED_GROUPS[0], "medium": (d0 >= SPEED_GROUPS[0]) & (d0 <= SPEED_GROUPS[1]),
              "slow": d0 > SPEED_GROUPS[1]}
    top = int(max(c.max() for c in counts))
    metrics = {"jump_times_s": [0.0, *JUMP_TIMES],
               "mean_submovements": [float(c.mean()) for c in counts],
               "submovement_histograms": [np.bincount(c, minlength=top + 1).tolist() for c in counts],
               "mean_vaf": [float(np.mean([f[1] for f in fc])) for fc in fits],
               "fits_below_criterion": [int(sum(f[1] < VAF for f in fc)) for fc in fits]}
    for g, sel in groups.items():
        metrics[f"mean_submovements_{g}"] = float(counts[0][sel].mean()) if sel.any() else None
        metrics[f"n_{g}"] = int(sel.sum())
        metrics[f"submovement_histogram_{g}"] = np.bincount(counts[0][sel], minlength=top + 1).tolist()
    metrics["policy_fingerprint"] = fingerprint(pol)
    _plot_fig7(ctx, conds, res, fits)
    _plot_fig8(ctx, conds, counts, top)
    _plot_fig9(ctx, counts[0], groups, top)
    m = metrics["mean_submovements"]
    late, early = [JUMP_TIMES.index(0.3) + 1, JUMP_TIMES.index(0.4) + 1], [0, JUMP_TIMES.index(0.1) + 1]
    g = [metrics[f"mean_submovements_{k}"] for k in ("fast", "medium", "slow")]
    claims = [
        Claim("later jumps (0.3, 0.4 s) need more submovements than no jump or an early (0.1 s) jump",
              min(m[i] for i in late) > max(m[i] for i in early),
              "mean submovements (no jump, 0.1 … 0.4 s): " + ", ".join(f"{x:.2f}" for x in m)),
        Claim("slower no-jump trials need more submovements (fast < medium < slow)",
              None not in g and _ordered(g),
              "fast/medium/slow: " + ", ".join("n/a" if x is None else f"{x:.2f}" for x in g)
              + f" (n = {metrics['n_fast']}/{metrics['n_medium']}/{metrics['n_slow']})"),
        Claim("the profiles, no-jump included, need multiple submovements at 99 % variance "
              f"(per condition, at most {ONE_PULSE_MAX:.1%} fitted by one pulse)",
              max(float((c == 1).mean()) for c in counts) <= ONE_PULSE_MAX,
              "profiles fitted by one pulse: " + ", ".join(f"{int((c == 1).sum())}/{c.size}" for c in counts)
              + " (no jump, 0.1 … 0.4 s)"),
        _fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims


def _cond_label(c: Condition) -> str:
    return "no jump" if not c.jumps else f"jump {c.jumps[0][0]:.1f} s"


def _plot_fig7(ctx, conds, res, fits):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(conds), 3, figsize=(11, 2.1 * len(conds)), sharex=True)
    for row, (c, r, fc) in enumerate(zip(conds, res, fits)):
        for col in range(3):
            ax = axes[row, col]
            n_sub, vaf, params = fc[col]
            v = r["v"][col]
            t = np.arange(v.size) * DT
            ax.plot(t, v, "r-", lw=1.2)
            ax.plot(t, sm.pulse_sum(t, params), "b-", lw=1.2)
            for p in params:
                ax.plot(t, sm.minimum_jerk_pulse(t, *p), "b--", lw=0.8)
            ax.set_title(f"{_cond_label(c)}: {n_sub} submovements", fontsize=8)
            if col == 0:
                ax.set_ylabel("velocity (m/s)")
            ax.set_xlim(0, 1.0)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("Fig. 7: decomposition at 99 % variance explained (red simulated, blue fit and submovements)")
    ctx.save_figure(fig, "fig7")


def _hist(ax, counts, top, title):
    ax.bar(np.arange(top + 1), np.bincount(counts, minlength=top + 1) / max(len(counts), 1), color="tab:blue")
    ax.set_title(f"{title} (n = {len(counts)})", fontsize=9)
    ax.set_xticks(range(1, top + 1))
    ax.set_xlim(0.4, top + 0.6)


def _plot_fig8(ctx, conds, counts, top):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(conds), figsize=(3 * len(conds), 3), sharey=True)
    for ax, c, n in zip(axes, conds, counts):
        _hist(ax, n, top, _cond_label(c))
        ax.set_xlabel("number of submovements")
    axes[0].set_ylabel("frequency")
    fig.suptitle("Fig. 8: submovements per trial by jump time (far jumps)", y=1.04)
    ctx.save_figure(fig, "fig8")


def _plot_fig9(ctx, counts, groups, top):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(9, 3), sharey=True)
    titles = {"fast": f"fast (< {SPEED_GROUPS[0]} s)", "medium": f"medium ({SPEED_GROUPS[0]}–{SPEED_GROUPS[1]} s)",
              "slow": f"slow (> {SPEED_GROUPS[1]} s)"}
    for ax, (g, sel) in zip(axes, groups.items()):
        _hist(ax, counts[sel], top, titles[g])
        ax.set_xlabel("number of submovements")
    axes[0].set_ylabel("frequency")
    fig.suptitle("Fig. 9: submovements by movement duration (no-jump trials)", y=1.04)
    ctx.save_figure(fig, "fig9")


# --- Fig. 10 ---------------------------------------------------------------------------------
def pm_conditions(duration: float = PM_WINDOW):
    x0 = (-PM_DISTANCE, 0.0, 0.0, 0.0, 0.0, 0.0)
    gates = ((VISION, 0.0, duration),)
    return [Condition(f"{'up' if s > 0 else 'down'}-{int(round(1e3 * tj))}", x0, duration, gates,
                      ((tj, (0.0, s * PM_JUMP, 0.0, 0.0, 0.0, 0.0)),))
            for s in (1.0, -1.0) for tj in PM_JUMP_TIMES]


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
    long = [Condition(c.name, c.x0, PM_HORIZON, ((VISION, 0.0, PM_HORIZON),), c.jumps) for c in conds]

    expected = [expected_path(pol, c, until=lambda X: np.isfinite(mean_speed_duration(X)))[:, :4] for c in long]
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
    _plot_fig10(ctx, conds, res, expected, ex)
    dur = metrics["duration_ms"]
    claims = [
        Claim("sharper turns for later jumps (largest heading change of the mean path grows with jump time)",
              _ordered(metrics["max_heading_change_deg"]),
              "expected path (deg): " + ", ".join(f"{x:.2f}" for x in metrics["max_heading_change_deg"])),
        Claim("more irregular mean speed for later jumps (irregularity index grows with jump time)",
              _ordered(metrics["speed_irregularity"]),
              "expected path: " + ", ".join(f"{x:.3f}" for x in metrics["speed_irregularity"])
              + f"; speed peaks {metrics['speed_peaks']}"),
        Claim("longer durations for later jumps (mean speed < 0.5 cm/s for 40 ms)",
              None not in dur and _ordered(dur),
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
        _fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims


def _plot_fig10(ctx, conds, res, expected, ex):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4))
    colors = dict(zip(PM_JUMP_TIMES, ("tab:red", "tab:green", "tab:blue")))
    win = res[0]["mean"].shape[0]
    t = np.arange(win) * DT
    for c, r, X, m in zip(conds, res, expected, ex):
        tj = c.jumps[0][0]
        col = colors[tj]
        label = f"{int(round(1e3 * tj))} ms" if c.name.startswith("up") else None
        pos_mc, pos_ex = pm_absolute(c, r["mean"]), pm_absolute(c, X)
        axes[0].plot(pos_ex[:, 0], pos_ex[:, 1], "-", color=col, lw=1.5, label=label)
        axes[0].plot(pos_mc[:, 0], pos_mc[:, 1], ":", color=col, lw=1)
        if c.name.startswith("up"):
            te = np.arange(X.shape[0]) * DT
            axes[1].plot(te, 1e2 * np.hypot(X[:, 2], X[:, 3]), "-", color=col, label=label)
            axes[1].plot(t, 1e2 * np.hypot(r["mean"][:, 2], r["mean"][:, 3]), ":", color=col, lw=0.8)
            k = X.shape[0] if m["duration_ms"] is None else int(round(m["duration_ms"] / 1e3 / DT)) + 1
            axes[2].plot(te[:k], 1e2 * pos_ex[:k, 1], "-", color=col, label=label)
            axes[2].plot(t, 1e2 * pos_mc[:, 1], ":", color=col, lw=0.8)
    for s in (1, -1):
        axes[0].plot(PM_DISTANCE, s * PM_JUMP, "ko", mfc="none")
    axes[0].plot(PM_DISTANCE, 0, "kx")
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x (m)"), axes[0].set_ylabel("y (m)")
    axes[0].set_title("(a) mean paths")
    axes[1].set_xlabel("time (s)"), axes[1].set_ylabel("mean speed (cm/s)")
    axes[1].set_title("(b) mean speed")
    axes[2].set_xlabel("time (s)"), axes[2].set_ylabel("corrective distance (cm)")
    axes[2].set_title("(c) along the jump axis, to the duration criterion")
    for ax in axes[1:]:
        ax.axvspan(0, PM_WINDOW, color="0.92", zorder=0)   # where the Monte-Carlo averages run
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle(f"Fig. 10: solid = expected path, dotted = mean of {ctx.trials} {ctx.plant}-plant trials over "
                 f"{PM_WINDOW} s (grey); printed point-mass parameters: the reach lasts ≈ "
                 f"{max(m['duration_ms'] or 0 for m in ex) / 1e3:.0f} s, not ≈ 1 s (module docstring)")
    ctx.save_figure(fig, "fig10")
