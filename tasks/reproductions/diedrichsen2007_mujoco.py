"""Diedrichsen 2007 on the MuJoCo pair (issue 6 §3): the gains, Fig. S1 and Fig. S3.

The supplement's experiment (S1–S10) on ``bimanual_pair`` — two planar two-link arms,
linearized with ``mjd_transitionFD`` at the start posture and then along the mean path (a
time-varying A[t]) into the supplement's cost and sensor structure, simulated in closed loop on
the nonlinear plant. Every modelling choice (senses,
noise, effort, targets, the field and the arm's stiffness as a lateral spring toward the hand's
planned path, all on the left hand through ``xfrc_applied`` and unknown to the controller) is in
:mod:`mjofc.tasks.experiments.bimanual`. The correction measures are the Euclidean module's
(:func:`mjofc.models.diedrichsen.correction_measures`) on the MuJoCo hands' true positions.

This module holds the pair's runs and figures for ``diedrichsen2007-gains``, ``-figS1`` and
``-figS3`` with ``--plant mujoco`` (registered in
:mod:`mjofc.tasks.reproductions.diedrichsen2007`, which turns the runs into the same metrics as
on the Euclidean model — :func:`~mjofc.tasks.reproductions.diedrichsen2007.s1_metrics`,
:func:`~mjofc.tasks.reproductions.diedrichsen2007.s3_metrics` — and evaluates the same claims
on them). ``diedrichsen2007-mujoco`` runs the gains and Fig. S1 on the pair together and adds
the comparison with the Euclidean model. The Euclidean model's traces come from its own
reproduction module (:func:`~mjofc.tasks.reproductions.diedrichsen2007.controller`,
:func:`~mjofc.tasks.reproductions.diedrichsen2007.corrections`) and
:func:`mjofc.models.diedrichsen.field_response`; nothing of that model is re-implemented here.

Mean traces are noise-free runs; ``figS1_mujoco_trials.png`` adds ±1 s.d. of ``ctx.trials``
trials with the paper's sensory noise (no motor noise), each field condition run with the same
random numbers as its no-field base, so that a hand that does not respond to the field has
exactly the base's trials.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...models import diedrichsen as dm
from ..experiments import bimanual as bm
from . import Claim, reproduction
from . import diedrichsen2007 as euclid

# --- parameters (Diedrichsen 2007, Suppl.; chosen values in mjofc.tasks.experiments.bimanual) ----------
STIFFNESS = bm.STIFFNESS
FIELD_GAIN = bm.FIELD_GAIN
CURSORS, DIRECTIONS = bm.CURSORS, bm.DIRECTIONS
ZERO = euclid.ZERO          # "exactly zero": block-diagonal gains, an unmoved hand (values are 0.0)
COLORS = euclid.COLORS
L_SITE, R_SITE = bm.PERTURBED_SITE, bm.OTHER_SITE


@lru_cache(maxsize=None)
def experiment(cursor: str) -> bm.BimanualExperiment:
    """The built and solved MuJoCo experiment for ``cursor`` (cached)."""
    return bm.build(cursor)


def _label(cursor: str) -> str:
    return "one cursor" if cursor == "one" else "two cursors"


def mujoco_corrections(cursor: str, stiffness: float = STIFFNESS, b: float = FIELD_GAIN) -> dict:
    """Noise-free field responses on the pair for both directions, their correction measures
    and the means over the directions: {"within", "between", "peak_ratio", "per_direction":
    {d: Corrections}, "responses": {d: bm.FieldResponse}}. ``ValueError`` naming the stiffness
    (or the field gain) when the closed loop diverges."""
    exp = experiment(cursor)
    resp = {d: bm.field_response(exp, dm.field_gain_for(d, b), stiffness) for d in DIRECTIONS}
    per = {d: bm.correction_measures(r) for d, r in resp.items()}
    return {"within": float(np.mean([c.within for c in per.values()])),
            "between": float(np.mean([c.between for c in per.values()])),
            "peak_ratio": float(np.mean([c.peak_ratio for c in per.values()])),
            "per_direction": per, "responses": resp}


def sweep_point(args) -> dict:
    """{"within", "between", "peak_ratio"} on the pair at (cursor, stiffness): one point of
    Fig. S3's sweep (module-level: picklable)."""
    cursor, k = args
    c = mujoco_corrections(cursor, k)
    return {key: c[key] for key in ("within", "between", "peak_ratio")}


def euclidean_traces(cursor: str, direction: str):
    """(FieldResponse, plant) of the Euclidean model: the Euclidean reproduction's controller
    and the module's own noise-free loop at the same field and stiffness."""
    plant = dm.bimanual_system()  # the plant euclid.controller is built on (its defaults)
    resp = dm.field_response(euclid.controller(cursor), plant, field_gain=dm.field_gain_for(direction, FIELD_GAIN),
                             stiffness=STIFFNESS, hand=euclid.PERTURBED)
    return resp, plant


def _rel(exp, path: np.ndarray, site: str) -> np.ndarray:
    """Hand path (N, 3) as (x, y) in the Euclidean plots' frame: world x, y from the start."""
    return np.column_stack([path[:, 0], path[:, 1] - exp.start[site][1]])


# --- the pair's runs, in the Euclidean reproductions' metrics ---------------------------------
def gains_metrics() -> dict:
    """offdiag_gain_ratio_{one,two}_cursor of the pair (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`)."""
    return {f"offdiag_gain_ratio_{c}_cursor": bm.offdiag_gain_ratio(experiment(c)) for c in CURSORS}


def figS1(ctx) -> dict:
    """Fig. S1 on the pair: the metrics of :func:`~mjofc.tasks.reproductions.diedrichsen2007.s1_metrics`
    from noise-free field responses and ``ctx.trials`` noisy trials per condition (the field and
    its no-field base with the same random numbers, one stream per cursor and direction, as on
    the Euclidean model); saves ``figS1_mujoco``, ``figS1_mujoco_trials`` and
    ``euclidean_vs_mujoco``."""
    exps = {c: experiment(c) for c in CURSORS}
    runs = {c: mujoco_corrections(c) for c in CURSORS}
    per, peak, trial_sd, change, noisy = {}, {}, {}, {}, {}
    for ci, c in enumerate(CURSORS):
        for j, d in enumerate(DIRECTIONS):
            r = runs[c]["responses"][d]
            per[c, d] = runs[c]["per_direction"][d]
            peak[c, d] = float(np.abs(r.field[L_SITE][:, 0] - r.base[L_SITE][:, 0]).max())
            stream = 10 * ci + j
            base = bm.noisy_trials(exps[c], 0.0, STIFFNESS, ctx.trials, ctx.rng(stream))
            res = bm.noisy_trials(exps[c], dm.field_gain_for(d, FIELD_GAIN), STIFFNESS, ctx.trials, ctx.rng(stream))
            noisy[c, d] = res
            trial_sd[c, d] = float(res.hand_vel[L_SITE][:, :, 0].std(axis=0, ddof=1).max())
            change[c, d] = float(np.abs(res.hand[R_SITE][:, :, :2] - base.hand[R_SITE][:, :, :2]).max())
    metrics = euclid.s1_metrics(per, peak, trial_sd, change)
    _figS1(ctx, exps, runs, metrics)
    _trials_figure(ctx, noisy)
    _comparison_figure(ctx, exps, runs, metrics)
    return metrics


# --- the combined reproduction -----------------------------------------------------------------
@reproduction("diedrichsen2007-mujoco", title="Bimanual feedback on the MuJoCo pair: gains and Fig. S1",
              source="Diedrichsen 2007, Suppl. S1–S10 and Fig. S1, on the MJCF pair (issue 6 §3)", trials=200,
              plants=("mujoco",))
def mujoco(ctx):
    """``diedrichsen2007-gains`` and ``diedrichsen2007-figS1`` on the pair in one run (their
    metrics, figures and claims), plus the comparison with the Euclidean model.

    offdiag_gain_ratio: Frobenius norm of L's between-arm blocks (each arm's commands on the
    other arm's joint, muscle and sensory-filter states) over that of the within-arm blocks,
    all time steps (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`). within / between
    correction: :func:`mjofc.models.diedrichsen.correction_measures` on the pair's hands,
    noise-free, means over the leftward and rightward fields; positive reduces the task error.
    Added here: ``euclidean_*`` (the Euclidean reproduction's corrections), the planned reach's
    end (the one-cursor hands splay outward) and the claim that the pair's between-hand
    correction has the Euclidean one's sign and order of magnitude.
    """
    gm, gc = euclid.gains(ctx)
    sm, sc = euclid.fig_s1(ctx)
    metrics = {**gm, **sm}
    exps = {c: experiment(c) for c in CURSORS}
    for c in CURSORS:
        ec = euclid.corrections(c)
        metrics[f"euclidean_within_correction_{c}_cursor"] = ec["within"]
        metrics[f"euclidean_between_correction_{c}_cursor"] = ec["between"]
        plan, start = exps[c].plan, exps[c].start
        metrics[f"planned_end_outward_offset_{c}_cursor_m"] = float(
            np.mean([-(plan[L_SITE][-1, 0] - start[L_SITE][0]), plan[R_SITE][-1, 0] - start[R_SITE][0]]))
        metrics[f"planned_end_forward_{c}_cursor_m"] = float(
            np.mean([plan[s][-1, 1] - start[s][1] for s in (L_SITE, R_SITE)]))
    metrics["spring_anchor"] = "path"
    metrics["state_dimension"] = exps["one"].lqg.n

    ratio = metrics["between_correction_one_cursor"] / metrics["euclidean_between_correction_one_cursor"]
    claims = gc + sc + [
        Claim("one cursor: the MuJoCo between-hand correction has the Euclidean model's sign and order of magnitude",
              1 / 3 < ratio < 3,
              f"MuJoCo {metrics['between_correction_one_cursor']:.4f} vs Euclidean "
              f"{metrics['euclidean_between_correction_one_cursor']:.4f} (ratio {ratio:.2f}, within 1/3..3)"),
    ]
    return metrics, claims


# --- figures ---------------------------------------------------------------------------------
def gains_figure(ctx, metrics):
    """``gains_mujoco``: the Euclidean and the MuJoCo gain-block norms side by side, and the
    pair's one-cursor gains at 600 ms."""
    import matplotlib.pyplot as plt

    exps = {c: experiment(c) for c in CURSORS}
    euclidean = euclid.gains_metrics()
    fig, axes = plt.subplots(1, 3, figsize=(18, 4.6), gridspec_kw={"width_ratios": [1, 1, 1.3], "wspace": 0.45})
    for c, ls in (("one", "-"), ("two", "--")):
        for ax, (w, b), dt, what in (
                (axes[0], euclid.gain_block_norms(euclid.controller(c).L), dm.DT, "hand"),
                (axes[1], bm.gain_norms(exps[c]), exps[c].dt, "arm")):
            t = np.arange(len(w)) * dt * 1000
            ax.plot(t, w, ls, color="k", label=f"within-{what}, {_label(c)}")
            ax.plot(t, b, ls, color="tab:orange", label=f"between-{what}, {_label(c)}")
    for ax, model, m in ((axes[0], "Euclidean", euclidean), (axes[1], "MuJoCo", metrics)):
        ax.set_xlabel("time (ms)"), ax.set_ylabel("gain norm (mixed units)")
        ax.set_title(f"{model}: norms of L's blocks, ratio {m['offdiag_gain_ratio_one_cursor']:.3f} (one), "
                     f"{m['offdiag_gain_ratio_two_cursor']:.1e} (two)", fontsize=9)
        ax.legend(fontsize=7), ax.grid(alpha=0.3)
    exp = exps["one"]
    ix = bm.arm_states(exp)
    labels = exp.lqg.state_labels
    # the sensory filter states get no gain (they drive neither plant nor cost): show the rest
    order = [i for arm in bm.ARMS for i in ix[arm] if "proprio" not in labels[i]]
    mid = 60
    L = np.abs(np.asarray(exp.policy.L)[mid][:, order])
    im = axes[2].imshow(np.log10(L + 1e-12), aspect="auto", cmap="viridis", vmin=-4)
    axes[2].axvline(len(order) / 2 - 0.5, color="w"), axes[2].axhline(1.5, color="w")
    axes[2].set_yticks(range(4), [exp.model.actuator(i).name for i in range(4)])
    axes[2].set_xticks(range(len(order)), [labels[i].replace("left_", "L ").replace("right_", "R ") for i in order],
                       rotation=90, fontsize=6)
    axes[2].set_title(f"MuJoCo: log10 |L| at {mid * 10} ms, one cursor (left arm | right arm states)", fontsize=9)
    fig.colorbar(im, ax=axes[2])
    fig.suptitle("Euclidean model and MuJoCo pair: block-diagonal gains for two cursors, coupled for one cursor")
    ctx.save_figure(fig, "gains_mujoco")


def _figS1(ctx, exps, runs, metrics):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(10, 11), sharex="row", sharey="row", layout="constrained",
                             gridspec_kw={"height_ratios": [0.45, 1, 1, 1]})
    rows = [("A", "y from start (cm)"), ("B", "forward velocity,\nperturbed hand (m/s)"),
            ("C", "lateral velocity,\nperturbed hand (m/s)"), ("D", "lateral velocity,\nunperturbed hand (m/s)")]
    for col, c in enumerate(CURSORS):
        exp = exps[c]
        for d in DIRECTIONS:
            r = runs[c]["responses"][d]
            t = r.time * 1000
            for s in (L_SITE, R_SITE):
                for path, kw in ((r.base[s], dict(color="0.5", lw=0.8)), (r.field[s], dict(color=COLORS[d]))):
                    p = _rel(exp, path, s)
                    axes[0, col].plot(p[:, 0] * 100, p[:, 1] * 100, **kw,
                                      label=f"{d} field" if s == L_SITE and path is r.field[s] else None)
            for row, (s, k) in enumerate(((L_SITE, 1), (L_SITE, 0), (R_SITE, 0)), start=1):
                axes[row, col].plot(t, r.base_vel[s][:, k], color="0.5", lw=0.8)
                axes[row, col].plot(t, r.field_vel[s][:, k], color=COLORS[d], label=f"{d} field")
        for g in exp.world_targets():
            axes[0, col].plot(g[0] * 100, (g[1] - exp.start[L_SITE][1]) * 100, "g*", ms=10)
        axes[0, col].set_aspect("equal"), axes[0, col].set_xlabel("x (cm)")
        axes[0, col].set_title(f"MuJoCo, {_label(c)}: within {metrics[f'within_correction_{c}_cursor']:.3f}, "
                               f"between {metrics[f'between_correction_{c}_cursor']:.3f}", fontsize=9)
        axes[0, col].legend(fontsize=7)
        for r_, (letter, label) in enumerate(rows):
            axes[r_, col].set_title(letter, loc="left", fontweight="bold")
            axes[r_, col].grid(alpha=0.3)
            if r_ == 3:
                axes[r_, col].set_xlabel("time (ms)")
            if col == 0:
                axes[r_, col].set_ylabel(label)
    fig.suptitle(f"Fig. S1 on the MuJoCo pair: lateral field on the left hand (b = {FIELD_GAIN:g} N·s/m),\n"
                 f"k = {STIFFNESS:g} N/m toward the planned path; noise-free; grey: no field; *: targets")
    ctx.save_figure(fig, "figS1_mujoco")


def _trials_figure(ctx, noisy):
    bands = {}
    for c in CURSORS:
        for d in DIRECTIONS:
            res = noisy[c, d]
            vs = [res.hand_vel[s][:, :, 0] for s in (L_SITE, R_SITE)]
            bands[c, d] = [(res.t, v.mean(axis=0), v.std(axis=0, ddof=1)) for v in vs]
    euclid.trial_band_figure(ctx, bands, lambda c: f"MuJoCo, {_label(c)}",
                             f"Fig. S1C–D on the MuJoCo pair: mean ± 1 s.d. of {ctx.trials} trials "
                             "(sensory noise, no motor noise)", "figS1_mujoco_trials")


def _comparison_figure(ctx, exps, runs, metrics):
    """Euclidean and MuJoCo side by side: hand paths, and the field's effect on the lateral
    velocities (field run minus no-field run; the MuJoCo hands' planned paths are not straight)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 4, figsize=(17, 9.5), sharex="row", sharey="row",
                             gridspec_kw={"height_ratios": [0.6, 1, 1]})
    for j, c in enumerate(CURSORS):
        ce, cm = 2 * j, 2 * j + 1
        for d in DIRECTIONS:
            er, plant = euclidean_traces(c, d)
            ix, te = plant.index, er.time * 1000
            for h in ("L", "R"):
                off = dm.HAND_OFFSET[h]
                for path, kw in ((er.base, dict(color="0.5", lw=0.8)), (er.field, dict(color=COLORS[d]))):
                    p = path[:, ix[f"{h}.p"]]
                    axes[0, ce].plot((p[:, 0] + off[0]) * 100, (p[:, 1] + off[1]) * 100, **kw)
            for row, h in ((1, "L"), (2, "R")):
                i = ix[f"{h}.v"][0]
                axes[row, ce].plot(te, er.field[:, i] - er.base[:, i], color=COLORS[d], label=f"{d} field")
            r = runs[c]["responses"][d]
            tm = r.time * 1000
            for s in (L_SITE, R_SITE):
                for path, kw in ((r.base[s], dict(color="0.5", lw=0.8)), (r.field[s], dict(color=COLORS[d]))):
                    p = _rel(exps[c], path, s)
                    axes[0, cm].plot(p[:, 0] * 100, p[:, 1] * 100, **kw)
            for row, s in ((1, L_SITE), (2, R_SITE)):
                axes[row, cm].plot(tm, r.field_vel[s][:, 0] - r.base_vel[s][:, 0], color=COLORS[d],
                                   label=f"{d} field")
        ec = euclid.corrections(c)
        for col, model, (w, b) in ((ce, "Euclidean", (ec["within"], ec["between"])),
                                   (cm, "MuJoCo", (metrics[f"within_correction_{c}_cursor"],
                                                   metrics[f"between_correction_{c}_cursor"]))):
            axes[0, col].set_title(f"{model}, {_label(c)}\nwithin {w:.3f}, between {b:.3f}", fontsize=9)
            axes[0, col].set_aspect("equal"), axes[0, col].set_xlabel("x (cm)")
            for row in range(3):
                axes[row, col].grid(alpha=0.3)
                if row:
                    axes[row, col].axhline(0, color="0.5", lw=0.8)
            axes[2, col].set_xlabel("time (ms)")
    axes[0, 0].set_ylabel("y from start (cm)")
    axes[1, 0].set_ylabel("lateral velocity change,\nperturbed hand (m/s)")
    axes[2, 0].set_ylabel("lateral velocity change,\nunperturbed hand (m/s)")
    axes[1, 0].legend(fontsize=7)
    fig.suptitle(f"Euclidean model (Suppl. S1–S10) and MuJoCo pair: field b = {FIELD_GAIN:g} N·s/m on the left hand, "
                 f"k = {STIFFNESS:g} N/m.\nPaths (grey: no field); velocities: field run minus no-field run")
    ctx.save_figure(fig, "euclidean_vs_mujoco")


def figS3_figure(ctx, metrics, euclidean):
    """``figS3_mujoco``: within and between correction against stiffness, the Euclidean model
    (left) and the MuJoCo pair (right), one and two cursors."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True, sharey="row")
    for col, (model, m) in enumerate((("Euclidean", euclidean), ("MuJoCo", metrics))):
        euclid.plot_s3(axes[:, col], m, title=model)
    fig.suptitle("Fig. S3, Euclidean model and MuJoCo pair: stiffer arm, more within-hand and less between-hand "
                 f"correction\n(noise-free; grey: the paper's fit, {STIFFNESS:g} N/m)")
    ctx.save_figure(fig, "figS3_mujoco")
