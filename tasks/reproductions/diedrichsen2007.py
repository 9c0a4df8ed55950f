"""Diedrichsen 2007, Suppl. Figs S1 and S3, the control gains and the stiffness fit.

Model (Suppl. eqs S1–S10; :mod:`mjofc.models.diedrichsen`, whose docstring gives the state
layout and every reading): per hand and axis, position, velocity, force (inertia 0.5 kg), two
40-ms muscle filters, a target state and four 15-ms sensory filter stages (the fourth sensed);
exponentially rising position/velocity costs up to MT = 900 ms (τcost = 51 ms, c_p = 40 m⁻²,
c_v = 5 s²/m², w_u = 5·10⁻⁵); Riccati (S10) + Kalman gains with sensory noise 0.02 m, 0.2 m/s,
1 N relative to state noise 1. Chosen here: Δt = 10 ms, the hands 20 cm apart reaching 10 cm
forward, a lateral field F_x = ±b v_y with b = 5 N·s/m on the left hand, and the perturbed
arm's stiffness (fitted in the paper: 129.9 N/m) as a lateral spring. The controller's
internal model has neither field nor stiffness (step 5 of the supplement's simulation loop).

Mean traces are noise-free runs of that loop (``figS1.png``); ``figS1_trials.png`` adds ±1 s.d.
of ``ctx.trials`` trials with the paper's sensory noise (no motor noise). The controller does
not know the arm's spring, which is undamped: after the correction the perturbed hand keeps
oscillating laterally at sqrt(k/l)/2π ≈ 2.6 Hz (Fig. S1C), so the correction measures use the
movement period only.

Plants. ``diedrichsen2007-gains``, ``-figS1`` and ``-figS3`` run on ``--plant linear`` (the
Euclidean model above) and ``--plant mujoco`` (the same experiment on the MJCF pair of two
two-link arms, :mod:`mjofc.tasks.experiments.bimanual`; the runs and figures are in
:mod:`mjofc.tasks.reproductions.diedrichsen2007_mujoco`). Both plants produce the same metric
names, and each claim is written once, as a function of those metrics (:func:`gains_claims`,
:func:`figS1_claims`, :func:`figS3_claims`), for both plants. On MuJoCo the figures put the
Euclidean model's traces beside the pair's. ``diedrichsen2007-fit`` is linear only (its
docstring says why).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...controllers.linear_sim import simulate
from ...models import diedrichsen as dm
from ..outputs.executor import run_map
from . import Claim, reproduction

# --- parameters (Diedrichsen 2007, Suppl.; chosen values in mjofc.models.diedrichsen) -------
STIFFNESS = dm.STIFFNESS            # N/m, fitted stiffness of the perturbed (left) arm
FIELD_GAIN = dm.FIELD_GAIN          # N·s/m, |b| of the lateral field F_x = ±b v_y (chosen)
DIRECTIONS = ("leftward", "rightward")
CURSORS = ("one", "two")
PERTURBED = "L"
STIFFNESS_SWEEP = (0.0, 10.0, 25.0, 50.0, 100.0, 129.9, 200.0, 400.0, 800.0, 1600.0, 3200.0)  # N/m
ZERO = 1e-9                         # "exactly zero": block-diagonal to rounding (values ~1e-17)
COLORS = {"leftward": "tab:red", "rightward": "tab:blue"}
PLANTS = ("linear", "mujoco")


def _mujoco():
    """The MuJoCo pair's runs and figures (imported late: that module imports this one)."""
    from . import diedrichsen2007_mujoco
    return diedrichsen2007_mujoco


# --- build and solve ----------------------------------------------------------------------
@lru_cache(maxsize=None)
def _system():
    return dm.bimanual_system()


@lru_cache(maxsize=None)
def controller(cursor: str):
    """The optimal policy (S10 + Kalman) for ``cursor`` on the internal model (cached)."""
    return dm.solve(dm.bimanual_problem(cursor, plant=_system()))


def corrections(cursor: str, stiffness: float = STIFFNESS, b: float = FIELD_GAIN) -> dict:
    """Within/between correction for both field directions and their means (module-level: picklable)."""
    plant, policy = _system(), controller(cursor)
    per = {d: dm.correction_measures(dm.field_response(policy, plant, field_gain=dm.field_gain_for(d, b),
                                                       stiffness=stiffness, hand=PERTURBED), plant)
           for d in DIRECTIONS}
    return {"within": float(np.mean([c.within for c in per.values()])),
            "between": float(np.mean([c.between for c in per.values()])),
            "peak_ratio": float(np.mean([c.peak_ratio for c in per.values()])), "per_direction": per}


def _sweep_point(args):
    cursor, k = args
    c = corrections(cursor, k)
    return {key: c[key] for key in ("within", "between", "peak_ratio")}


def _label(cursor: str) -> str:
    return "one cursor" if cursor == "one" else "two cursors"


def sd_max(sd: np.ndarray, ix: dict) -> float:
    """The largest across-trial s.d. of the perturbed hand's lateral velocity (m/s)."""
    return float(sd[:, ix[f"{PERTURBED}.v"][0]].max())


def _trend(values, ys) -> float:
    from scipy.stats import spearmanr
    return float(spearmanr(values, ys).statistic)


def gain_block_norms(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(within (N-1,), between (N-1,)): Frobenius norms of the Euclidean gains L[t]'s within-hand
    blocks (each hand's commands on its own states) and between-hand blocks (on the other's)."""
    ix = _system().index
    within = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix[h]] ** 2, axis=(1, 2)) for h in dm.HANDS))
    between = np.sqrt(sum(np.sum(L[:, dm.CONTROL[h]][:, :, ix["R" if h == "L" else "L"]] ** 2, axis=(1, 2))
                          for h in dm.HANDS))
    return within, between


# --- gains --------------------------------------------------------------------------------
def gains_metrics() -> dict:
    """offdiag_gain_ratio_{one,two}_cursor of the Euclidean controllers."""
    plant = _system()
    return {f"offdiag_gain_ratio_{c}_cursor": dm.offdiag_gain_ratio(controller(c).L, plant) for c in CURSORS}


def gains_claims(m: dict) -> list:
    """The gains' claims, from the metrics of either plant."""
    one, two = m["offdiag_gain_ratio_one_cursor"], m["offdiag_gain_ratio_two_cursor"]
    return [
        Claim("two cursors: the gains are block-diagonal (between-hand blocks ≈ 0)", two < ZERO,
              f"ratio {two:.2e} < {ZERO:g}"),
        Claim("one cursor: the between-hand blocks are clearly non-zero", one > 0.1,
              f"ratio {one:.3f} > 0.1"),
    ]


@reproduction("diedrichsen2007-gains", title="Control gains: independent vs coupled hands (Suppl. S10)",
              source="Diedrichsen 2007, Suppl. 'Derivation of the Optimal Control Policy'", trials=1,
              plants=PLANTS)
def gains(ctx):
    """Between-hand blocks of L[t] for one and two cursors (deterministic; ``trials`` unused).

    offdiag_gain_ratio: Frobenius norm of the between-hand blocks (left commands on right-hand
    states and vice versa) over that of the within-hand blocks, all time steps together.
    ``--plant mujoco``: the gains of the pair's LQG model, between-arm blocks being each arm's
    commands on the other arm's joint, muscle and sensory-filter states
    (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`); ``gains_mujoco.png`` shows the
    Euclidean and the MuJoCo block norms side by side.
    """
    if ctx.plant == "mujoco":
        mj = _mujoco()
        metrics = mj.gains_metrics()
        mj.gains_figure(ctx, metrics)
    else:
        metrics = gains_metrics()
        _gains_figure(ctx)
    return metrics, gains_claims(metrics)


def _gains_figure(ctx):
    import matplotlib.pyplot as plt

    plant = _system()
    ix = plant.index
    series = {c: controller(c).L for c in CURSORS}
    t = np.arange(series["one"].shape[0]) * plant.dt * 1000
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for cursor, ls in (("one", "-"), ("two", "--")):
        L = series[cursor]
        wn, bn = gain_block_norms(L)
        axes[0].plot(t, wn, ls, color="k", label=f"within-hand, {_label(cursor)}")
        axes[0].plot(t, bn, ls, color="tab:orange", label=f"between-hand, {_label(cursor)}")
        ux = dm.CONTROL["R"][0]
        axes[1].plot(t, L[:, ux, ix["L.p"][0]], ls, color="tab:purple", label=f"$u_{{R,x}}$ on $p_{{L,x}}$, {cursor}")
        axes[1].plot(t, L[:, ux, ix["L.v"][0]], ls, color="tab:green", label=f"$u_{{R,x}}$ on $v_{{L,x}}$, {cursor}")
    axes[0].set_ylabel("gain norm"), axes[0].set_title("norms of the gain blocks")
    axes[1].set_ylabel("gain"), axes[1].set_title("right-hand command on left-hand state (between)")
    for ax in axes[:2]:
        ax.set_xlabel("time (ms)"), ax.legend(fontsize=7), ax.grid(alpha=0.3)
    mid = 60
    im = axes[2].imshow(np.abs(series["one"][mid]), aspect="auto", cmap="viridis")
    axes[2].axvline(dm.PER_HAND - 0.5, color="w"), axes[2].axhline(1.5, color="w")
    axes[2].set_yticks(range(4), ["$u_{L,x}$", "$u_{L,y}$", "$u_{R,x}$", "$u_{R,y}$"])
    axes[2].set_xlabel("state (left hand 0–27 | right hand 28–55)")
    axes[2].set_title(f"|L| at {mid * 10} ms, one cursor")
    fig.colorbar(im, ax=axes[2])
    fig.suptitle("Optimal gains: block-diagonal for two cursors, coupled for one cursor")
    ctx.save_figure(fig, "gains")


# --- Fig. S1 ------------------------------------------------------------------------------
def s1_metrics(per: dict, peak: dict, trial_sd: dict, noisy_change: dict) -> dict:
    """The Fig. S1 metrics of either plant, from results per (cursor, direction): ``per``
    :class:`mjofc.models.diedrichsen.Corrections` (noise-free runs), ``peak`` the perturbed
    hand's largest lateral displacement from its no-field path (m, whole run), ``trial_sd`` the
    largest across-trial s.d. of its lateral velocity (m/s), ``noisy_change`` the largest change
    of the unperturbed hand's position that the field causes in the noisy trials (m; field and
    no-field trials with the same random numbers)."""
    m = {}
    for c in CURSORS:
        cs = [per[c, d] for d in DIRECTIONS]
        m[f"within_correction_{c}_cursor"] = float(np.mean([x.within for x in cs]))
        m[f"between_correction_{c}_cursor"] = float(np.mean([x.between for x in cs])) + 0.0  # no "-0.0"
        m[f"between_peak_ratio_{c}_cursor"] = float(np.mean([x.peak_ratio for x in cs])) + 0.0
        for d in DIRECTIONS:
            m[f"within_correction_{c}_cursor_{d}"] = float(per[c, d].within)
            m[f"between_correction_{c}_cursor_{d}"] = float(per[c, d].between) + 0.0
            m[f"peak_lateral_displacement_{c}_cursor_{d}_m"] = float(peak[c, d])
            m[f"trial_sd_lateral_velocity_{c}_cursor_{d}_m_s"] = float(trial_sd[c, d])
            m[f"noisy_unperturbed_hand_max_change_{c}_cursor_{d}_m"] = float(noisy_change[c, d])
    m["stiffness_n_per_m"] = STIFFNESS
    m["field_gain_n_s_per_m"] = FIELD_GAIN
    return m


def figS1_claims(m: dict) -> list:
    """Fig. S1's claims, from the metrics of either plant (:func:`s1_metrics`)."""
    b2 = [m[f"between_correction_two_cursor_{d}"] for d in DIRECTIONS]
    b1 = [m[f"between_correction_one_cursor_{d}"] for d in DIRECTIONS]
    pr = m["between_peak_ratio_one_cursor"]
    n2 = max(m[f"noisy_unperturbed_hand_max_change_two_cursor_{d}_m"] for d in DIRECTIONS)
    n1 = min(m[f"noisy_unperturbed_hand_max_change_one_cursor_{d}_m"] for d in DIRECTIONS)
    w = [m[f"within_correction_{c}_cursor_{d}"] for c in CURSORS for d in DIRECTIONS]
    return [
        Claim("two cursors: the unperturbed hand does not correct (between-hand correction ≈ 0 in both "
              "fields; its noisy trials are unchanged by the field)",
              max(abs(v) for v in b2) < ZERO and n2 < ZERO,
              f"between {b2[0]:.1e} (leftward), {b2[1]:.1e} (rightward); noisy trials change by at most {n2:.1e} m"),
        Claim("one cursor: the unperturbed hand corrects, against the field (reducing the cursor error)",
              min(b1) > 0.01 and pr > 0.2 and n1 > 1e-4,
              f"between {b1[0]:.3f} (leftward), {b1[1]:.3f} (rightward) > 0.01; its peak displacement is "
              f"{pr:.2f} of the perturbed hand's (> 0.2); the field moves it by >= {n1:.1e} m in the noisy trials"),
        Claim("both: the perturbed hand corrects its own displacement (within-hand correction > 0.5)",
              min(w) > 0.5, "within " + ", ".join(f"{v:.3f}" for v in w) + " (one L, one R, two L, two R fields)"),
    ]


def _figS1_linear(ctx) -> tuple[dict, dict]:
    """The Euclidean model's Fig. S1 metrics and runs {(cursor, direction): (FieldResponse, trial s.d.)}."""
    plant = _system()
    ix = plant.index
    px, rp = ix[f"{PERTURBED}.p"][0], ix["R.p"]
    per, peak, trial_sd, change, runs = {}, {}, {}, {}, {}
    for ci, cursor in enumerate(CURSORS):
        policy = controller(cursor)
        per_dir = corrections(cursor)["per_direction"]
        base_true = dm.true_problem(policy.problem, dm.perturbed_plant(plant, field_gain=0.0, stiffness=STIFFNESS))
        for j, d in enumerate(DIRECTIONS):
            gain = dm.field_gain_for(d, FIELD_GAIN)
            resp = dm.field_response(policy, plant, field_gain=gain, stiffness=STIFFNESS, hand=PERTURBED)
            true = dm.true_problem(policy.problem, dm.perturbed_plant(plant, field_gain=gain, stiffness=STIFFNESS))
            stream = 10 * ci + j  # the field and its no-field base draw the same random numbers
            field = simulate(policy, ctx.trials, ctx.rng(stream), plant=true).x
            base = simulate(policy, ctx.trials, ctx.rng(stream), plant=base_true).x
            sd = field.std(axis=0, ddof=1)
            runs[cursor, d] = (resp, sd)
            per[cursor, d] = per_dir[d]
            peak[cursor, d] = float(np.abs(resp.field[:, px] - resp.base[:, px]).max())
            trial_sd[cursor, d] = sd_max(sd, ix)
            change[cursor, d] = float(np.abs(field[:, :, rp] - base[:, :, rp]).max())
    return s1_metrics(per, peak, trial_sd, change), runs


@reproduction("diedrichsen2007-figS1", title="Force field on the left hand, one vs two cursors (Fig. S1)",
              source="Diedrichsen 2007, Suppl. 'Force-Field Simulations', Fig. S1", trials=200, plants=PLANTS)
def fig_s1(ctx):
    """Leftward and rightward field on the left hand; the controller assumes no field.

    Measures (:func:`mjofc.models.diedrichsen.correction_measures`), over the movement (until
    the forward speed falls below 10 % of its peak), against D0, the lateral displacement the
    field would cause with neither feedback nor stiffness:

    * within = 1 - Σ d_P / Σ D0: the fraction of the uncorrected perturbation the perturbed hand
      removes (feedback and stiffness); positive reduces the error.
    * between = -Σ d_U / Σ D0: the unperturbed hand's displacement against the field; positive
      is the direction that reduces the one-cursor error (0: no response).

    d_P, d_U: lateral displacement of the perturbed / unperturbed hand, signed along the field.
    Metrics without a direction are means over the two field directions; ``ctx.trials`` noisy
    trials (sensory noise, no motor noise) per condition give the trial s.d. and, run with the
    same random numbers without the field, the field's effect on the unperturbed hand
    (:func:`s1_metrics`).

    ``--plant mujoco``: the same on the MuJoCo pair (noise-free closed loops of
    :func:`mjofc.tasks.experiments.bimanual.field_response`, :func:`mjofc.tasks.experiments.bimanual.noisy_trials`);
    figures ``figS1_mujoco.png``, ``figS1_mujoco_trials.png`` and ``euclidean_vs_mujoco.png``
    (the Euclidean model's and the pair's traces side by side).
    """
    if ctx.plant == "mujoco":
        metrics = _mujoco().figS1(ctx)
    else:
        metrics, runs = _figS1_linear(ctx)
        _figS1_figures(ctx, runs, metrics)
    return metrics, figS1_claims(metrics)


def _figS1_figures(ctx, runs, metrics):
    import matplotlib.pyplot as plt

    ix = _system().index
    fig, axes = plt.subplots(4, 2, figsize=(10, 11.5), sharex="row", sharey="row", layout="constrained",
                             gridspec_kw={"height_ratios": [0.55, 1, 1, 1]})  # row A: equal axes, flat
    rows = [("A", "y (cm)"), ("B", "forward velocity,\nperturbed hand (m/s)"),
            ("C", "lateral velocity,\nperturbed hand (m/s)"), ("D", "lateral velocity,\nunperturbed hand (m/s)")]
    traces = (("L", 1), ("L", 0), ("R", 0))  # (hand, axis) of panels B, C, D
    for col, cursor in enumerate(CURSORS):
        for d in DIRECTIONS:
            resp, _ = runs[cursor, d]
            t = resp.time * 1000
            for hand in dm.HANDS:
                off = dm.HAND_OFFSET[hand]
                for path, kw in ((resp.base, dict(color="0.5", lw=0.8)), (resp.field, dict(color=COLORS[d]))):
                    p = path[:, ix[f"{hand}.p"]]
                    axes[0, col].plot((p[:, 0] + off[0]) * 100, (p[:, 1] + off[1]) * 100, **kw,
                                      label=f"{d} field" if hand == "L" and path is resp.field else None)
            for r, (hand, k) in enumerate(traces, start=1):
                i = ix[f"{hand}.v"][k]
                axes[r, col].plot(t, resp.base[:, i], color="0.5", lw=0.8)
                axes[r, col].plot(t, resp.field[:, i], color=COLORS[d], label=f"{d} field")
        axes[0, col].set_aspect("equal"), axes[0, col].set_xlabel("x (cm)")
        axes[0, col].set_title(f"{_label(cursor)}: within "
                               f"{metrics[f'within_correction_{cursor}_cursor']:.3f}, between "
                               f"{metrics[f'between_correction_{cursor}_cursor']:.3f}", fontsize=9)
        axes[0, col].legend(fontsize=7)
        for r, (letter, label) in enumerate(rows):
            axes[r, col].set_title(letter, loc="left", fontweight="bold")
            axes[r, col].grid(alpha=0.3)
            if r:
                axes[r, col].set_xlabel("time (ms)")
            if col == 0:
                axes[r, col].set_ylabel(label)
    fig.suptitle(f"Fig. S1: lateral field on the left hand (b = {FIELD_GAIN:g} N·s/m, k = {STIFFNESS:g} N/m), "
                 "mean responses; grey: no field")
    ctx.save_figure(fig, "figS1")

    # trial variability: the paper's sensory noise, no motor noise
    bands = {}
    for cursor in CURSORS:
        for d in DIRECTIONS:
            resp, sd = runs[cursor, d]
            bands[cursor, d] = [(resp.time, resp.field[:, ix[f"{hand}.v"][0]], sd[:, ix[f"{hand}.v"][0]])
                                for hand in ("L", "R")]
    trial_band_figure(ctx, bands, _label, f"Fig. S1C–D with trial variability: mean ± 1 s.d. of {ctx.trials} "
                      "trials (sensory noise 0.02 m, 0.2 m/s, 1 N; no motor noise)", "figS1_trials")


def trial_band_figure(ctx, bands, title, suptitle: str, name: str) -> None:
    """Lateral velocity of the perturbed (top) and unperturbed (bottom) hand, mean ± 1 s.d., one
    column per cursor condition. ``bands[cursor, direction]`` = [(t s, mean, sd)] for the two rows;
    ``title(cursor)`` labels a column."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True, sharey="row")
    for col, cursor in enumerate(CURSORS):
        for d in DIRECTIONS:
            for r, (t, m, sd) in enumerate(bands[cursor, d]):
                axes[r, col].plot(1000 * t, m, color=COLORS[d], label=f"{d} field")
                axes[r, col].fill_between(1000 * t, m - sd, m + sd, color=COLORS[d], alpha=0.15, lw=0)
        axes[0, col].set_title(title(cursor))
        axes[1, col].set_xlabel("time (ms)")
        for r in range(2):
            axes[r, col].grid(alpha=0.3)
    axes[0, 0].set_ylabel("lateral velocity,\nperturbed hand (m/s)")
    axes[1, 0].set_ylabel("lateral velocity,\nunperturbed hand (m/s)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(suptitle)
    ctx.save_figure(fig, name)


# --- Fig. S3 ------------------------------------------------------------------------------
def sweep(point, ks, *, processes=None, label: str = "figS3") -> dict:
    """{cursor: [point((cursor, k)) for k in ks]}: a stiffness sweep of ``point`` (a picklable
    function returning {"within", "between", "peak_ratio"}), in parallel (:func:`run_map`)."""
    jobs = [(c, k) for c in CURSORS for k in ks]
    out = iter(run_map(point, jobs, label=label, processes=processes))
    return {c: [next(out) for _ in ks] for c in CURSORS}


def s3_metrics(ks, res: dict) -> dict:
    """The Fig. S3 metrics of either plant from a :func:`sweep`: ``*_vs_stiffness`` are the
    one-cursor values, ``*_vs_stiffness_two_cursor`` the two-cursor ones."""
    metrics = {"stiffness_values": [float(k) for k in ks]}
    for c in CURSORS:
        suffix = "" if c == "one" else "_two_cursor"
        for q in ("within", "between", "peak_ratio"):
            key = f"{q}_vs_stiffness{suffix}" if q != "peak_ratio" else f"between_peak_ratio_vs_stiffness{suffix}"
            metrics[key] = [float(r[q]) + 0.0 for r in res[c]]
    metrics["trend_spearman"] = {"within_vs_stiffness": _trend(ks, metrics["within_vs_stiffness"]),
                                 "between_vs_stiffness": _trend(ks, metrics["between_vs_stiffness"])}
    return metrics


def figS3_claims(m: dict) -> list:
    """Fig. S3's claims, from the metrics of either plant (:func:`s3_metrics`)."""
    ks = m["stiffness_values"]
    rho_w, rho_b = m["trend_spearman"]["within_vs_stiffness"], m["trend_spearman"]["between_vs_stiffness"]
    b1, b2 = m["between_vs_stiffness"], m["between_vs_stiffness_two_cursor"]
    pr = m["between_peak_ratio_vs_stiffness"]
    w = np.asarray(m["within_vs_stiffness"])
    low = [f"{k:g}" for k, v in zip(ks, pr) if not v > 0.2]
    return [
        # 11 deterministic settings: a rank correlation of ±0.9 is a monotone trend, not chance
        Claim("within-hand correction rises with stiffness (one cursor)", rho_w > 0.9 and bool(np.all(np.diff(w) > 0)),
              f"Spearman rho = {rho_w:+.2f}, from {w[0]:.3f} to {w[-1]:.3f}"),
        Claim("between-hand correction falls with stiffness (one cursor)", rho_b < -0.9,
              f"Spearman rho = {rho_b:+.2f}, from {b1[0]:.3f} to {b1[-1]:.4f}"),
        Claim("one vs two cursors holds across the range: shared correction with one cursor, none with two",
              min(b1) > 0 and max(abs(v) for v in b2) < ZERO,
              f"one cursor: between >= {min(b1):.4f} > 0; two cursors: |between| <= {max(abs(v) for v in b2):.1e}"),
        Claim("one cursor, across the range: the unperturbed hand's peak displacement is more than 0.2 of "
              "the perturbed hand's", min(pr) > 0.2,
              f"peak ratio >= {min(pr):.2f}" + (f"; <= 0.2 at k = {', '.join(low)} N/m" if low else " > 0.2")),
    ]


@reproduction("diedrichsen2007-figS3", title="Correction rates against arm stiffness (Fig. S3)",
              source="Diedrichsen 2007, Suppl. 'Sensitivity Analysis of Arm Stiffness', Fig. S3", trials=1,
              plants=PLANTS)
def fig_s3(ctx):
    """Within- and between-hand correction (as in Fig. S1) over stiffness 0–3200 N/m
    (deterministic; ``trials`` unused). ``*_vs_stiffness`` are the one-cursor values.

    ``--plant mujoco``: the same measures on the MuJoCo pair over the same stiffness values,
    the perturbed arm's lateral spring toward its planned path, from noise-free closed loops
    (:func:`mjofc.tasks.experiments.bimanual.field_response`); the Euclidean sweep is run too, for
    ``figS3_mujoco.png``, which puts the Euclidean and the MuJoCo curves side by side.

    Divergence: the spring is an explicit force on MuJoCo's 10-ms Euler step, so a stiff enough
    one makes the loop unstable — on the pair between 30,000 and 33,000 N/m (one cursor;
    between 33,000 and 36,000 with two), on the Euclidean model at 25,000 N/m. Every value of
    the sweep (at most 3,200 N/m) is an order of magnitude below that and runs. A value that
    diverged is not dropped or clipped: ``bimanual`` raises a ``ValueError`` naming the
    stiffness (the MuJoCo sweep runs first, so with ``--plant mujoco`` it is the pair's
    message), the reproduction stops, and no ``metrics.json`` is written — the trend claims
    need every point of the sweep.
    """
    ks = list(STIFFNESS_SWEEP)
    processes = 1 if ctx.quick else None
    if ctx.plant == "mujoco":
        mj = _mujoco()
        metrics = s3_metrics(ks, sweep(mj.sweep_point, ks, processes=processes, label="figS3 (MuJoCo)"))
        euclid = s3_metrics(ks, sweep(_sweep_point, ks, processes=processes, label="figS3"))
        mj.figS3_figure(ctx, metrics, euclid)
    else:
        metrics = s3_metrics(ks, sweep(_sweep_point, ks, processes=processes, label="figS3"))
        _figS3_figure(ctx, metrics)
    return metrics, figS3_claims(metrics)


def plot_s3(axes, metrics, *, title: str = ""):
    """Within (axes[0]) and between (axes[1]) correction against stiffness, one and two cursors."""
    ks = metrics["stiffness_values"]
    kplot = np.maximum(ks, 3.0)  # k = 0 drawn at the left edge of the log axis
    for c, ls in (("one", "o-"), ("two", "s--")):
        suffix = "" if c == "one" else "_two_cursor"
        axes[0].plot(kplot, metrics[f"within_vs_stiffness{suffix}"], ls, label=_label(c))
        axes[1].plot(kplot, metrics[f"between_vs_stiffness{suffix}"], ls, label=_label(c))
    for ax, name in zip(axes, ("within-hand correction", "between-hand correction")):
        ax.set_xscale("log"), ax.axvline(STIFFNESS, color="0.6", lw=0.8)
        ax.set_xlabel("arm stiffness (N/m; k = 0 at the left edge)"), ax.set_ylabel(name)
        ax.legend(fontsize=8), ax.grid(alpha=0.3)
        if title:
            ax.set_title(title)


def _figS3_figure(ctx, metrics):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    plot_s3(axes, metrics)
    fig.suptitle("Fig. S3: stiffer arm, more within-hand and less between-hand correction "
                 f"(grey: the paper's fit, {STIFFNESS:g} N/m)")
    ctx.save_figure(fig, "figS3")


# --- stiffness fit ------------------------------------------------------------------------
FIT_DIRECTION = "rightward"


def synthetic_observation(trials: int, rng: np.random.Generator, *, stiffness: float = STIFFNESS,
                          cursor: str = "two", direction: str = FIT_DIRECTION):
    """"Observed" data: the mean lateral velocity of the perturbed hand over ``trials`` noisy
    trials (the paper's sensory noise, no motor noise) at a known ``stiffness``; (time_s, v)."""
    plant, policy = _system(), controller(cursor)
    gain = dm.field_gain_for(direction, FIELD_GAIN)
    true = dm.true_problem(policy.problem, dm.perturbed_plant(plant, field_gain=gain, stiffness=stiffness))
    x = simulate(policy, trials, rng, plant=true).x
    return np.arange(policy.N) * plant.dt, x[:, :, plant.index[f"{PERTURBED}.v"][0]].mean(axis=0)


@reproduction("diedrichsen2007-fit", title="Stiffness fit to the perturbed hand's lateral velocity",
              source="Diedrichsen 2007, Suppl. 'Sensitivity Analysis of Arm Stiffness' (129.9 N/m)", trials=1000,
              plants=("linear", "mujoco"))
def fit(ctx):
    """Least-squares stiffness from two-cursor data (:func:`mjofc.models.diedrichsen.fit_stiffness`).

    The experiment's data are not available; the "observed" trace is the mean of ``ctx.trials``
    simulated trials with sensory noise at k = 129.9 N/m (rightward field), and the fit has to
    recover that k. ``mjofc fit-stiffness DATA.csv`` runs the same fit on a measured trace.

    ``--plant mujoco``: the same search (``fit_stiffness(simulate=...)``) with the MuJoCo pair as
    the model of the trace, and "observed" data from noisy MuJoCo trials at 129.9 N/m
    (:func:`mjofc.tasks.experiments.bimanual.noisy_trials`; the left hand's lateral velocity, averaged).
    """
    gain = dm.field_gain_for(FIT_DIRECTION, FIELD_GAIN)
    if ctx.plant == "mujoco":
        from ..experiments import bimanual as bm

        exp = bm.build("two")
        observed = bm.noisy_trials(exp, gain, STIFFNESS, ctx.trials, ctx.rng(0))
        t, v = observed.t, observed.hand_vel["left_hand"][:, :, 0].mean(axis=0)

        def simulate(k):
            resp = bm.field_response(exp, gain, k)
            return resp.time, resp.field_vel["left_hand"][:, 0]

        res = dm.fit_stiffness(t, v, field_gain=gain, cursor="two", simulate=simulate, grid_points=60)
    else:
        t, v = synthetic_observation(ctx.trials, ctx.rng(0))
        res = dm.fit_stiffness(t, v, field_gain=gain, cursor="two", policy=controller("two"), plant=_system())
    err = abs(res.stiffness - STIFFNESS) / STIFFNESS
    metrics = {"true_stiffness": STIFFNESS, "fitted_stiffness": res.stiffness, "relative_error": err,
               "rms_residual_m_s": res.rms_residual, "n_samples": res.n_samples}

    import matplotlib.pyplot as plt
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax0.plot(t * 1000, v, ".", color="0.4", label=f"'observed' (mean of {ctx.trials} noisy trials)")
    ax0.plot(res.time_s * 1000, res.simulated, color="tab:red", label=f"fit: k = {res.stiffness:.1f} N/m")
    ax0.set_xlabel("time (ms)"), ax0.set_ylabel("lateral velocity, perturbed hand (m/s)")
    ax0.legend(fontsize=8), ax0.grid(alpha=0.3)
    ax1.loglog(np.maximum(res.grid, 1.0), res.grid_sse, color="k")
    ax1.axvline(STIFFNESS, color="tab:blue", lw=1, label=f"true {STIFFNESS:g} N/m")
    ax1.axvline(res.stiffness, color="tab:red", ls="--", lw=1, label="fitted")
    ax1.set_xlabel("stiffness (N/m)"), ax1.set_ylabel("sum of squared residuals (m²/s²)")
    ax1.legend(fontsize=8), ax1.grid(alpha=0.3)
    fig.suptitle("Stiffness fit (two cursors): least squares on the perturbed hand's lateral velocity")
    ctx.save_figure(fig, "fit")

    claims = [Claim("the fit recovers the stiffness the data were simulated with (within 5 %)",
                    err < 0.05 and not res.at_bound,
                    f"fitted {res.stiffness:.1f} N/m, true {STIFFNESS:g} N/m ({100 * err:.2f} %)")]
    return metrics, claims
