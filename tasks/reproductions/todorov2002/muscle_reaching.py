"""Todorov & Jordan 2002, Discussion: directional reaching asymmetries, on the six-muscle arm.

The Discussion lists, among the properties of reaching that the optimal feedback control
framework accounts for, "(iv) directional reaching asymmetries ... of the arm" (the anisotropic
inertia of the arm). Here the framework runs on a plant with muscles:
eight center-out reaches of 10 cm from the start posture of ``two_link_arm_muscles``. That is
the planar two-link arm driven by six MuJoCo muscles (MotorNet's ``RigidTendonArm26`` after
Kistemaker et al. 2010), with a linear first-order activation of 40 ms (``tau``). Each reach is
planned by the bounded iterative LQG of the generic ``reach`` task
(:mod:`mjofc.tasks.experiments.reach`, task-space costs, excitations in [0, 1]) and run in
closed loop on MuJoCo with its delayed, noisy senses and signal-dependent motor noise.

Choices (the paper runs no such simulation):

* The task options are the ``reach`` task's defaults (``effort`` its default for a plant of
  muscles, 1 per excitation² per second; at 0.1, the default for forces, the driver converges
  in only 4 of the 8 directions, ``tests/test_muscle_reach.py``) and ``tau`` = 40 ms.
* The asymmetry is in the peak hand speed, the same movement time and cost in every
  direction. The claim's criterion, as in :mod:`.criteria`: the fastest and the slowest
  directions' mean peak speeds differ by more than ``Z`` = 3 combined standard errors over the
  trials.
* The paper ties the asymmetry to the arm's inertia; the speeds here come from the whole
  plant (inertia and muscle geometry), which the claim does not separate.

A claim that needs muscles: co-contraction against the signal-dependent noise. Its source is
not in ``../shared/seeds``: Koelewijn & van den Bogert (bioRxiv 2020.07.07.191197, PeerJ 2022
10: e13085; their abstracts read, quoted in the claim, the papers themselves not) find
co-contraction optimal for effort-minimizing control of a one-joint pendulum with two
antagonist muscles, "especially ... in systems with high uncertainty", and attribute it to the
muscles' mechanical properties and the time delay, both of which this plant has. Their
uncertainty is a noise moment added at the joint; the one swept here is the signal-dependent
motor noise of Todorov & Jordan 2002, which grows with the excitation and so charges
co-contraction by construction. Berret & Jean 2020 (PLoS Comput Biol 16: e1007414; abstract
read) state that stochastic optimal closed-loop control models "typically fail in explaining
muscle co-contraction". What is derived here: the reach toward :data:`COCONTRACTION_DEG` is
planned at each motor noise of :data:`NOISE_LEVELS` (√s; the default 0.02 among them), and the
co-contraction of a plan is :func:`cocontraction`, the mean over the reach of Σ over the three
antagonist pairs of min(excitation of the flexor, of the extensor), taken on the driver's
noise-free commands (the feedforward the controller chooses; the closed loop's commands,
clamped at 0 around a noisy mean, would show a rectified noise as co-contraction). Criterion:
it strictly increases with the noise level (a plan has no sampling error).

It does not come out. The planned co-contraction is 1.8e-4, 1.1e-4, 1.3e-4, 4.1e-4 and 1.0e-3
at the five levels (0.3, 0.2, 0.2, 0.8, 1.7 % of the total excitation): it dips from 0.005 to
0.01 √s, then grows tenfold to 0.08 √s, always under 2 % of the excitation — reciprocal
activation. The dip is not the driver's tolerance: with path and cost tolerances 100 times
tighter (1e-6) the values are 1.9e-4 and 1.1e-4. On a finer grid of nine levels from 0.005 to
0.08 √s its Spearman correlation with the noise is 0.78 (p = 0.013).

A sensitivity run, every run: the same reach planned with every excitation kept >=
:data:`FLOOR` = 0.05 (a co-contraction of 0.15; the driver's ``u_min``) and run on MuJoCo, at
0.02 and 0.08 √s. At the default 0.02 √s the floor lowers the realized cost from 0.81 ± 0.04 to
0.35 ± 0.01 (the default run: 200 trials, seed 0), while the driver's expected cost rises from
0.22 to 0.33: without the floor 67 % of the closed loop's commands sit at zero (7 % with it),
held at the bound by the plan or clamped there by MuJoCo where the feedback asks a resting
muscle to push, which the expected cost, computed on the linear model, does not see; the plan's
realized cost is nearly four times its expected one. At 0.08 √s the floor raises the realized
cost (0.70 ± 0.10 → 4.9 ± 0.6), but its plan there has not converged in 30 iterations. One
floor at two noise levels says no more than this: a forced co-contraction can lower the
realized cost at the default noise, which the iterative LQG does not find. The departure's
recorded range: the co-contraction share (the index over the mean total excitation) below 5 %
at every noise level.
"""

from __future__ import annotations

import warnings

import numpy as np

from ...experiments import reach as reach_task
from ...sim.closed_loop import run_closed_loop
from .. import check, departure, paper, reproduction
from .criteria import Z, exceeds, se_of_mean

DIRECTIONS_DEG = tuple(range(0, 360, 45))   # the eight center-out targets
DISTANCE = 0.10                             # m
OPTIONS = dict(tau=0.04)                    # linear activation (s); the task's default effort for muscles
PLANT = "two_link_arm_muscles"
NOISE_LEVELS = (0.005, 0.01, 0.02, 0.04, 0.08)  # motor noise densities (√s) of the co-contraction sweep
OPTIONS_NOISE = reach_task.DEFAULTS["motor_noise"]  # the center-out reaches' motor noise
COCONTRACTION_DEG = 90                       # the sweep's direction
#: the antagonist pairs (flexor, extensor) by actuator index: shoulder, elbow, biarticular
ANTAGONISTS = ((0, 1), (2, 3), (4, 5))
#: the departure's recorded range: co-contraction share of the total excitation, every level
COCONTRACTION_SHARE_RANGE = (0.0, 0.05)
#: the sensitivity run: every excitation of the plan kept >= FLOOR (a forced co-contraction of
#: 3 × FLOOR), at these motor noises (√s)
FLOOR, FLOOR_NOISES = 0.05, (0.02, 0.08)


def cocontraction(u: np.ndarray) -> float:
    """Co-contraction of excitations ``u`` (N-1, 6): the mean over time of Σ over
    :data:`ANTAGONISTS` of min(flexor, extensor) (0 for purely reciprocal activation)."""
    u = np.asarray(u, float)
    return float(np.mean(sum(np.minimum(u[:, f], u[:, e]) for f, e in ANTAGONISTS)))


def _planned(built) -> np.ndarray:
    """The plan's noise-free excitations (N-1, 6), as MuJoCo clamps them to [0, 1]."""
    return np.clip(built.ilqg.u_path, 0.0, 1.0)


def _plan(angle_deg: float, floor: float | None = None, **options):
    """The reach toward ``angle_deg`` planned by the bounded iterative LQG; ``floor``: the
    plan's lower bound on every excitation (default the plant's, 0)."""
    a = np.deg2rad(angle_deg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a driver that does not converge is reported by a claim
        s = reach_task.setup(PLANT, target=(DISTANCE * np.cos(a), DISTANCE * np.sin(a)), **OPTIONS, **options)
        return reach_task.solve_setup(s, **({} if floor is None else {"u_min": np.full(s.model.nu, floor)}))


def noise_sweep(levels=NOISE_LEVELS, angle_deg: float = COCONTRACTION_DEG, known: dict | None = None) -> dict:
    """The reach toward ``angle_deg`` planned at each motor noise of ``levels`` (√s): per level
    the co-contraction index of the planned excitations, their mean total excitation (Σ over
    the six muscles, mean over time) and the driver's verdict. ``known``: {level: built reach}
    already planned (the default level's reach of the center-out set); the new plans are added
    to it."""
    rows = []
    known = {} if known is None else known
    for level in levels:
        built = known[level] = known.get(level) or _plan(angle_deg, motor_noise=level)
        u = _planned(built)
        rows.append((cocontraction(u), float(u.sum(axis=1).mean()), bool(built.ilqg.converged)))
    cc, total, conv = zip(*rows)
    return {"motor_noise": list(levels), "cocontraction": list(cc), "total_excitation": list(total),
            "converged": list(conv)}


def floor_sensitivity(plans: dict, trials: int, rng_of, angle_deg: float = COCONTRACTION_DEG) -> dict:
    """The sensitivity run of the co-contraction departure: at each motor noise of
    :data:`FLOOR_NOISES`, the plan of ``plans`` ({noise: built reach}) and the plan with every
    excitation >= :data:`FLOOR`, each run for ``trials`` closed-loop trials on MuJoCo
    (``rng_of(k)``: the k-th run's generator); per run the planned co-contraction, the driver's
    expected cost and verdict, the realized cost's mean and s.e. over the trials and the
    fraction of the closed loop's commands at zero."""
    out = {"motor_noise": list(FLOOR_NOISES), "floor": FLOOR}
    runs = []
    for k, (level, floor) in enumerate((lv, f) for lv in FLOOR_NOISES for f in (None, FLOOR)):
        built = plans[level] if floor is None else _plan(angle_deg, floor, motor_noise=level)
        res = run_closed_loop(built.lqg, built.model, built.policy, trials, rng_of(k))
        runs.append({"motor_noise": level, "floor": 0.0 if floor is None else floor,
                     "cocontraction": cocontraction(_planned(built)),
                     "expected_cost": float(built.ilqg.expected_cost), "converged": bool(built.ilqg.converged),
                     "cost": float(res.cost.mean()), "cost_se": se_of_mean(res.cost),
                     "ctrl_at_zero": float((res.ctrl <= 0.0).mean())})
    out["runs"] = runs
    return out


def center_out(angle_deg: float, trials: int, rng: np.random.Generator) -> dict:
    """One reach: the plan (the driver's verdict) and ``trials`` closed-loop trials on MuJoCo;
    the hand's world path (trials, N, 2), the per-trial peak speeds (m/s) and the target."""
    built = _plan(angle_deg)
    res = run_closed_loop(built.lqg, built.model, built.policy, trials, rng, hand_sites=("hand",))
    hand = res.hand["hand"][:, :, :2]
    speed = np.linalg.norm(np.diff(hand, axis=1), axis=2) / built.lqg.dt
    return dict(hand=hand, peak=speed.max(axis=1), speed=speed, dt=built.lqg.dt, target=np.asarray(built.target)[:2],
                start=np.asarray(built.start)[:2], converged=bool(built.ilqg.converged),
                iterations=int(built.ilqg.iterations), ctrl=(float(res.ctrl.min()), float(res.ctrl.max())),
                built=built)


def claims_of(metrics: dict) -> list:
    peak, se = np.asarray(metrics["peak_speed_m_s"]), np.asarray(metrics["peak_speed_se_m_s"])
    hi, lo = int(np.argmax(peak)), int(np.argmin(peak))
    gap, gap_se = peak[hi] - peak[lo], float(np.hypot(se[hi], se[lo]))
    ends = np.asarray(metrics["end_error_mean_path_mm"])
    return [
        paper("directional reaching asymmetries: the peak hand speed depends on the direction",
              gap > Z * gap_se,
              f"peak speed {peak[hi]:.3f} m/s at {DIRECTIONS_DEG[hi]}° against {peak[lo]:.3f} m/s at "
              f"{DIRECTIONS_DEG[lo]}° ({gap / gap_se:.0f} s.e.); all directions "
              + ", ".join(f"{d}°: {p:.3f}" for d, p in zip(DIRECTIONS_DEG, peak)),
              quote="(iv) directional reaching asymmetries", where="Discussion",
              criterion=f"fastest minus slowest mean peak speed > {Z:g} combined s.e. over the trials"),
        check("the iterative LQG converges in every direction and the mean hand ends inside the 1-cm target",
              all(metrics["converged"]) and bool((ends < 10.0).all()),
              f"iterations {metrics['iterations']}; mean end points {np.round(ends, 2).tolist()} mm from the targets"),
        _cocontraction_claim(metrics["noise_sweep"], metrics.get("floor_sensitivity")),
        check("excitations stay in [0, 1] (MuJoCo clamps ctrl to ctrlrange)",
              metrics["ctrl_min"] >= 0.0 and metrics["ctrl_max"] <= 1.0,
              f"min {metrics['ctrl_min']:.3g}, max {metrics['ctrl_max']:.3g}"),
    ]


def _floor_pairs(sens: dict) -> list:
    """(noise level, the plan's run, the floored plan's run) per level of the sensitivity run."""
    by = {(r["motor_noise"], r["floor"]): r for r in sens["runs"]}
    return [(level, by[(level, 0.0)], by[(level, sens["floor"])]) for level in sens["motor_noise"]]


def _floor_detail(sens: dict) -> str:
    parts = []
    for level, free, held in _floor_pairs(sens):
        parts.append(f"at {level:g} √s realized cost {held['cost']:.3g} ± {held['cost_se']:.2g} with the floor "
                     f"(co-contraction {held['cocontraction']:.2f}, driver converged {held['converged']}, "
                     f"{100 * held['ctrl_at_zero']:.0f} % of the commands at 0) against {free['cost']:.3g} ± "
                     f"{free['cost_se']:.2g} without ({100 * free['ctrl_at_zero']:.0f} % at 0); the driver's "
                     f"expected {held['expected_cost']:.3g} and {free['expected_cost']:.3g}")
    return f"sensitivity run, every excitation of the plan >= {sens['floor']:g}: " + "; ".join(parts)


def _cocontraction_reason(sens: dict | None) -> str:
    """Why the claim departs, its sensitivity part built from this run's numbers."""
    text = ("the iterative LQG plans reciprocal activation at every noise level (co-contraction under 2 % of the "
            "total excitation); the noise swept grows with the excitation, unlike the source's additive moment "
            "noise (module docstring)")
    if sens is None:
        return text
    said, found = [], False
    for level, free, held in _floor_pairs(sens):
        diff, se = free["cost"] - held["cost"], float(np.hypot(free["cost_se"], held["cost_se"]))
        verdict = ("lowers" if exceeds(diff, se) else "raises" if exceeds(-diff, se)
                   else f"does not change (within {Z:g} s.e.)")
        said.append(f"{verdict} the realized cost at {level:g} √s"
                    + ("" if held["converged"] else " (that plan not converged)"))
        found = found or verdict == "lowers"
    return (text + f"; with every excitation >= {sens['floor']:g} (the sensitivity run) the plan " + " and ".join(said)
            + (": a co-contraction that pays, which the driver, its expected cost blind to MuJoCo's clamp at zero, "
               "does not find" if found else ""))


def _cocontraction_claim(sweep: dict, sens: dict | None = None):
    cc, total = np.asarray(sweep["cocontraction"]), np.asarray(sweep["total_excitation"])
    share = cc / total
    rises = bool(np.all(np.diff(cc) > 0))
    levels = ", ".join(f"{n:g} √s: {c:.2g} ({100 * s:.1f} %)" for n, c, s in zip(sweep["motor_noise"], cc, share))
    return departure(
        "co-contraction (Σ over antagonist pairs of min(flexor, extensor) excitation) rises with the "
        "signal-dependent motor noise", rises,
        f"planned co-contraction (share of the total excitation) at {COCONTRACTION_DEG}°: {levels}; "
        f"drivers converged: {sweep['converged']}" + ("" if sens is None else "; " + _floor_detail(sens)),
        quote="Co-contraction is especially optimal for difficult tasks, represented by a small maximum "
              "deviation, or in systems with high uncertainty.",
        where="Koelewijn & van den Bogert 2020, bioRxiv 2020.07.07.191197, abstract (not in the seeds)",
        reason=_cocontraction_reason(sens),
        measured=float(share.max()), expected=COCONTRACTION_SHARE_RANGE)


@reproduction("todorov2002-muscle-center-out",
              title="Center-out reaches of the six-muscle arm: directional asymmetries (Discussion (iv))",
              source="Todorov & Jordan 2002, Discussion; plant: MotorNet RigidTendonArm26 (Kistemaker et al. 2010)",
              trials=200, plants=("mujoco",), min_trials=20)
def muscle_center_out(ctx):
    runs = [center_out(d, ctx.trials, ctx.rng(i)) for i, d in enumerate(DIRECTIONS_DEG)]
    metrics = {
        "directions_deg": list(DIRECTIONS_DEG),
        "peak_speed_m_s": [float(r["peak"].mean()) for r in runs],
        "peak_speed_se_m_s": [se_of_mean(r["peak"]) for r in runs],
        "end_error_mean_path_mm": [float(np.linalg.norm(r["hand"][:, -1].mean(0) - r["target"]) * 1e3) for r in runs],
        "converged": [r["converged"] for r in runs], "iterations": [r["iterations"] for r in runs],
        "ctrl_min": min(r["ctrl"][0] for r in runs), "ctrl_max": max(r["ctrl"][1] for r in runs),
    }
    plans = {OPTIONS_NOISE: runs[DIRECTIONS_DEG.index(COCONTRACTION_DEG)]["built"]}
    metrics["noise_sweep"] = noise_sweep(known=plans)
    metrics["floor_sensitivity"] = floor_sensitivity(plans, ctx.trials, lambda k: ctx.rng(100 + k))
    ctx.save_figure(_figure(runs, ctx.trials, metrics["noise_sweep"], metrics["floor_sensitivity"]), "center_out")
    return metrics, claims_of(metrics)


def _figure(runs, trials: int, sweep: dict, sens: dict):
    import matplotlib.pyplot as plt

    fig, ((ax, bx), (cx, dx)) = plt.subplots(2, 2, figsize=(12, 9.5))
    colours = plt.cm.tab10(np.arange(len(runs)))
    for r, d, c in zip(runs, DIRECTIONS_DEG, colours):
        for h in r["hand"][:5]:
            ax.plot(*(h - r["start"]).T * 100, color=c, lw=0.5, alpha=0.4)
        ax.plot(*(r["hand"].mean(0) - r["start"]).T * 100, color=c, lw=2)
        ax.plot(*(r["target"] - r["start"]) * 100, "*", color=c, ms=12, mec="k")
        t = np.arange(r["speed"].shape[1]) * r["dt"]
        bx.plot(t, r["speed"].mean(0), color=c, lw=2, label=f"{d}°")
    ax.set(xlabel="x from start (cm)", ylabel="y from start (cm)", aspect="equal",
           title="hand paths (5 trials each, mean bold; targets ★)")
    bx.set(xlabel="time (s)", ylabel="hand speed (m/s)", title="mean speed profile per direction")
    bx.legend(ncol=2, fontsize=8)
    noise = np.asarray(sweep["motor_noise"])
    share = 100 * np.asarray(sweep["cocontraction"]) / np.asarray(sweep["total_excitation"])
    cx.plot(noise, sweep["total_excitation"], "o-", color="0.4", label="total excitation (Σ of 6 muscles; left)")
    cx.set_xscale("log")
    cx.set_xticks(noise, [f"{n:g}" for n in noise], minor=False)
    cx.set_xticks([], minor=True)
    cx.set(xlabel="motor noise density (√s)", ylabel="mean planned excitation",
           title=f"planned excitation vs signal-dependent noise ({COCONTRACTION_DEG}° reach)")
    cx.set_ylim(bottom=0)
    cc = cx.twinx()
    cc.plot(noise, share, "s-", color="C3", label="co-contraction, % of the total (right)")
    cc.set_ylabel("co-contraction (Σ pairs min(flex, ext)), % of the excitation", color="C3")
    cc.set_ylim(0, max(5.0, 1.2 * share.max()))
    cx.legend(handles=cx.get_lines() + cc.get_lines(), fontsize=8, loc="center left")
    pairs = _floor_pairs(sens)
    x = np.arange(len(pairs))
    for k, (label, colour) in enumerate((("plan of the iterative LQG", "0.4"),
                                         (f"every excitation >= {sens['floor']:g}", "C3"))):
        rows = [pair[1 + k] for pair in pairs]
        xs = x + (k - 0.5) * 0.2
        dx.errorbar(xs, [r["cost"] for r in rows], yerr=[r["cost_se"] for r in rows], fmt="o", color=colour,
                    label=f"{label}: realized (mean ± s.e.)", capsize=4, ms=7)
        dx.plot(xs, [r["expected_cost"] for r in rows], "x", color=colour, ms=9,
                label=f"{label}: the driver's expected cost")
    dx.set_yscale("log")
    dx.yaxis.set_major_formatter(plt.matplotlib.ticker.FormatStrFormatter("%g"))
    dx.yaxis.set_minor_formatter(plt.matplotlib.ticker.FormatStrFormatter("%g"))
    dx.set_xticks(x, [f"{lv:g} √s" for lv in sens["motor_noise"]])
    dx.set_xlim(-0.6, len(x) - 0.4)
    dx.set(xlabel="motor noise density", ylabel="cost", title="sensitivity run: forced co-contraction, on MuJoCo")
    dx.legend(fontsize=7)
    fig.suptitle(f"six-muscle arm on MuJoCo, bounded iterative LQG, {trials} trials per direction "
                 "(Todorov & Jordan 2002 Discussion (iv))")
    fig.tight_layout()
    return fig
