"""The figures of Diedrichsen 2007's reproductions, on the Euclidean model and on the MuJoCo pair
(the Euclidean model's traces beside the pair's). Each function draws from runs it is given
(or from the cached models of :mod:`.euclidean` and :mod:`.pair`) and saves through
``ctx.save_figure``.
"""

from __future__ import annotations

import numpy as np

from ....models import diedrichsen as dm
from ...experiments import bimanual as bm
from .euclidean import controller, corrections, gain_block_norms, gains_metrics, system, traces
from .metrics import COLORS, CURSORS, DIRECTIONS, FIELD_GAIN, STIFFNESS, cursor_label
from .pair import L_SITE, R_SITE, experiment

__all__ = ["gains_figure", "gains_mujoco_figure", "figS1_figure", "trial_band_figure", "figS1_mujoco_figure",
           "figS1_mujoco_trials_figure", "comparison_figure", "plot_s3", "figS3_figure", "figS3_mujoco_figure",
           "fit_figure"]


# why the hands still move late in the trials and at their end (900 ms): the model's behaviour
def end_motion_mean(euclidean: bool = True) -> str:
    """The noise-free runs: the steep end weights of S8, and the spring the controller does not know."""
    f = np.sqrt(STIFFNESS / dm.MASS) / (2 * np.pi)
    spring = f", undamped ({f:.1f} Hz)" if euclidean else ""
    return ("The late and final motion is the model's: the S8 weights rise only in the last ~150 ms (τcost = 51 ms),\n"
            "so the field's deviation is corrected late; what still moves at 900 ms is the arm's spring k, which\n"
            f"the controller's model lacks{spring}; without it the hands end at rest")


END_MOTION_TRIALS = ("Single trials still move at 900 ms, either hand, field or not: the model's behaviour. Its "
                     "estimator, designed for state noise s.d. 1 (Suppl.),\nfollows the sensory noise; a longer "
                     "horizon or larger end weights do not stop it (with state noise 0.01 they end below 0.05 m/s)")


def _rel(exp, path: np.ndarray, site: str) -> np.ndarray:
    """Hand path (N, 3) as (x, y) in the Euclidean plots' frame: world x, y from the start."""
    return np.column_stack([path[:, 0], path[:, 1] - exp.start[site][1]])


# --- gains --------------------------------------------------------------------------------
def gains_figure(ctx):
    """``gains``: the Euclidean gain-block norms over time, the between-hand gains, |L| at 600 ms."""
    import matplotlib.pyplot as plt

    plant = system()
    ix = plant.index
    series = {c: controller(c).L for c in CURSORS}
    t = np.arange(series["one"].shape[0]) * plant.dt * 1000
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), layout="constrained")
    for cursor, ls in (("one", "-"), ("two", "--")):
        L = series[cursor]
        wn, bn = gain_block_norms(L)
        axes[0].plot(t, wn, ls, color="k", label=f"within-hand, {cursor_label(cursor)}")
        axes[0].plot(t, bn, ls, color="tab:orange", label=f"between-hand, {cursor_label(cursor)}")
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
    fig.suptitle("Optimal gains of the Euclidean model (Suppl. S10): block-diagonal for two cursors, coupled for one "
                 "cursor")
    ctx.save_figure(fig, "gains")


def gains_mujoco_figure(ctx, metrics):
    """``gains_mujoco``: the Euclidean and the MuJoCo gain-block norms side by side, and the
    pair's one-cursor gains at 600 ms."""
    import matplotlib.pyplot as plt

    exps = {c: experiment(c) for c in CURSORS}
    euclidean = gains_metrics()
    fig, axes = plt.subplots(1, 3, figsize=(18, 4.6), gridspec_kw={"width_ratios": [1, 1, 1.3], "wspace": 0.45})
    for c, ls in (("one", "-"), ("two", "--")):
        for ax, (w, b), dt, what in (
                (axes[0], gain_block_norms(controller(c).L), dm.DT, "hand"),
                (axes[1], bm.gain_norms(exps[c]), exps[c].dt, "arm")):
            t = np.arange(len(w)) * dt * 1000
            ax.plot(t, w, ls, color="k", label=f"within-{what}, {cursor_label(c)}")
            ax.plot(t, b, ls, color="tab:orange", label=f"between-{what}, {cursor_label(c)}")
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
    axes[2].set_yticks(range(4), [exp.model.actuator(i).name.replace("_", " ") for i in range(4)])
    axes[2].set_xticks(range(len(order)), [labels[i].replace("left_", "L ").replace("right_", "R ").replace("_", " ")
                                           for i in order],
                       rotation=90, fontsize=6)
    axes[2].set_title(f"MuJoCo: log10 |L| at {mid * 10} ms, one cursor (left arm | right arm states)", fontsize=9)
    fig.colorbar(im, ax=axes[2])
    fig.suptitle("Euclidean model and MuJoCo pair: block-diagonal gains for two cursors, coupled for one cursor")
    ctx.save_figure(fig, "gains_mujoco")


# --- Fig. S1 ------------------------------------------------------------------------------
def figS1_figure(ctx, runs, metrics):
    """``figS1`` (mean responses, panels A–D) and ``figS1_trials`` (± 1 s.d. of the noisy trials)
    of the Euclidean model; ``runs[cursor, direction]`` = (FieldResponse, trial s.d. (N, n))."""
    import matplotlib.pyplot as plt

    ix = system().index
    fig, axes = plt.subplots(4, 2, figsize=(10, 13), sharex="row", sharey="row", layout="constrained",
                             gridspec_kw={"height_ratios": [0.8, 1, 1, 1]})  # row A: equal axes, the full width
    rows = [("A", "y (cm)"), ("B", "forward velocity,\nperturbed hand (m/s)"),
            ("C", "lateral velocity,\nperturbed hand (m/s)"), ("D", "lateral velocity,\nunperturbed hand (m/s)")]
    panels = (("L", 1), ("L", 0), ("R", 0))  # (hand, axis) of panels B, C, D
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
            for r, (hand, k) in enumerate(panels, start=1):
                i = ix[f"{hand}.v"][k]
                axes[r, col].plot(t, resp.base[:, i], color="0.5", lw=0.8)
                axes[r, col].plot(t, resp.field[:, i], color=COLORS[d], label=f"{d} field")
        axes[0, col].set_aspect("equal"), axes[0, col].set_xlabel("x (cm)")
        axes[0, col].set_title(f"{cursor_label(cursor)}: within "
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
    fig.suptitle(f"Fig. S1: lateral field on the left hand (b = {FIELD_GAIN:g} N·s/m), its arm's stiffness "
                 f"k = {STIFFNESS:g} N/m; noise-free runs; grey: no field\n{end_motion_mean()}", fontsize=10)
    ctx.save_figure(fig, "figS1")

    # trial variability: the paper's sensory noise, no motor noise
    bands = {}
    for cursor in CURSORS:
        for d in DIRECTIONS:
            resp, sd = runs[cursor, d]
            bands[cursor, d] = [(resp.time, resp.field[:, ix[f"{hand}.v"][0]], sd[:, ix[f"{hand}.v"][0]])
                                for hand in ("L", "R")]
    trial_band_figure(ctx, bands, cursor_label, f"Fig. S1C–D with trial variability: mean ± 1 s.d. of "
                      f"{ctx.trials} trials (b = {FIELD_GAIN:g} N·s/m, k = {STIFFNESS:g} N/m; sensory noise "
                      f"0.02 m, 0.2 m/s, 1 N; no motor noise)\n{END_MOTION_TRIALS}", "figS1_trials")


def trial_band_figure(ctx, bands, title, suptitle: str, name: str) -> None:
    """Lateral velocity of the perturbed (top) and unperturbed (bottom) hand, mean ± 1 s.d., one
    column per cursor condition. ``bands[cursor, direction]`` = [(t s, mean, sd)] for the two rows;
    ``title(cursor)`` labels a column."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.8), sharex=True, sharey="row", layout="constrained")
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
    fig.suptitle(suptitle, fontsize=10)
    ctx.save_figure(fig, name)


def figS1_mujoco_figure(ctx, exps, runs, metrics):
    """``figS1_mujoco``: Fig. S1's panels A–D on the pair (noise-free runs)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(10, 12), sharex="row", sharey="row", layout="constrained",
                             gridspec_kw={"height_ratios": [0.6, 1, 1, 1]})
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
        axes[0, col].set_title(f"MuJoCo, {cursor_label(c)}: within {metrics[f'within_correction_{c}_cursor']:.3f}, "
                               f"between {metrics[f'between_correction_{c}_cursor']:.3f}", fontsize=9)
        axes[0, col].legend(fontsize=7)
        for r_, (letter, label) in enumerate(rows):
            axes[r_, col].set_title(letter, loc="left", fontweight="bold")
            axes[r_, col].grid(alpha=0.3)
            if r_ == 3:
                axes[r_, col].set_xlabel("time (ms)")
            if col == 0:
                axes[r_, col].set_ylabel(label)
    fig.suptitle(f"Fig. S1 on the MuJoCo pair: lateral field on the left hand (b = {FIELD_GAIN:g} N·s/m), a lateral "
                 f"spring\nk = {STIFFNESS:g} N/m toward its planned path; noise-free runs; grey: no field; *: targets\n"
                 f"{end_motion_mean(euclidean=False)}", fontsize=10)
    ctx.save_figure(fig, "figS1_mujoco")


def figS1_mujoco_trials_figure(ctx, noisy):
    """``figS1_mujoco_trials``: the pair's lateral velocities, mean ± 1 s.d. of the noisy trials."""
    bands = {}
    for c in CURSORS:
        for d in DIRECTIONS:
            res = noisy[c, d]
            vs = [res.hand_vel[s][:, :, 0] for s in (L_SITE, R_SITE)]
            bands[c, d] = [(res.t, v.mean(axis=0), v.std(axis=0, ddof=1)) for v in vs]
    trial_band_figure(ctx, bands, lambda c: f"MuJoCo, {cursor_label(c)}",
                             f"Fig. S1C–D on the MuJoCo pair: mean ± 1 s.d. of {ctx.trials} trials (b = "
                             f"{FIELD_GAIN:g} N·s/m, k = {STIFFNESS:g} N/m; sensory noise, no motor noise)\n"
                             f"{END_MOTION_TRIALS}", "figS1_mujoco_trials")


def comparison_figure(ctx, exps, runs, metrics):
    """Euclidean and MuJoCo side by side: hand paths, and the field's effect on the lateral
    velocities (field run minus no-field run; the MuJoCo hands' planned paths are not straight)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 4, figsize=(17, 9), sharex="row", sharey="row", layout="constrained",
                             gridspec_kw={"height_ratios": [0.45, 1, 1]})
    for j, c in enumerate(CURSORS):
        ce, cm = 2 * j, 2 * j + 1
        for d in DIRECTIONS:
            er, plant = traces(c, d), system()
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
        ec = corrections(c)
        for col, model, (w, b) in ((ce, "Euclidean", (ec["within"], ec["between"])),
                                   (cm, "MuJoCo", (metrics[f"within_correction_{c}_cursor"],
                                                   metrics[f"between_correction_{c}_cursor"]))):
            axes[0, col].set_title(f"{model}, {cursor_label(c)}\nwithin {w:.3f}, between {b:.3f}", fontsize=9)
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
                 f"k = {STIFFNESS:g} N/m; noise-free runs.\nPaths (grey: no field); velocities: field run minus "
                 "no-field run")
    ctx.save_figure(fig, "euclidean_vs_mujoco")


# --- Fig. S3 ------------------------------------------------------------------------------
def plot_s3(axes, metrics, *, title: str = ""):
    """Within (axes[0]) and between (axes[1]) correction against stiffness, one and two cursors."""
    ks = metrics["stiffness_values"]
    kplot = np.maximum(ks, 3.0)  # k = 0 drawn at the left edge of the log axis
    for c, ls in (("one", "o-"), ("two", "s--")):
        suffix = "" if c == "one" else "_two_cursor"
        axes[0].plot(kplot, metrics[f"within_vs_stiffness{suffix}"], ls, label=cursor_label(c))
        axes[1].plot(kplot, metrics[f"between_vs_stiffness{suffix}"], ls, label=cursor_label(c))
    for ax, name in zip(axes, ("within-hand correction", "between-hand correction")):
        ax.set_xscale("log"), ax.axvline(STIFFNESS, color="0.6", lw=0.8)
        ax.set_xlabel("arm stiffness (N/m; k = 0 at the left edge)"), ax.set_ylabel(name)
        ax.legend(fontsize=8), ax.grid(alpha=0.3)
        if title:
            ax.set_title(title)


def figS3_figure(ctx, metrics):
    """``figS3``: the Euclidean model's corrections against stiffness."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    plot_s3(axes, metrics)
    fig.suptitle("Fig. S3: stiffer arm, more within-hand and less between-hand correction\n"
                 f"(field b = {FIELD_GAIN:g} N·s/m on the left hand, noise-free; grey: the paper's fit, {STIFFNESS:g} N/m)")
    ctx.save_figure(fig, "figS3")


def figS3_mujoco_figure(ctx, metrics, euclidean):
    """``figS3_mujoco``: within and between correction against stiffness, the Euclidean model
    (left) and the MuJoCo pair (right), one and two cursors."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True, sharey="row")
    for col, (model, m) in enumerate((("Euclidean", euclidean), ("MuJoCo", metrics))):
        plot_s3(axes[:, col], m, title=model)
    fig.suptitle("Fig. S3, Euclidean model and MuJoCo pair: stiffer arm, more within-hand and less between-hand "
                 f"correction\n(field b = {FIELD_GAIN:g} N·s/m on the left hand, noise-free; grey: the paper's fit, "
                 f"{STIFFNESS:g} N/m)")
    ctx.save_figure(fig, "figS3_mujoco")


# --- stiffness fit ------------------------------------------------------------------------
def fit_figure(ctx, t, v, res) -> None:
    """``fit``: the "observed" trace (t s, v m/s) and the fitted model, and the sum of squares
    on the search grid (``res``: :class:`mjofc.tasks.experiments.stiffness_fit.FitResult`)."""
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
    fig.suptitle(f"Stiffness fit (two cursors, {ctx.plant} plant, field b = {FIELD_GAIN:g} N·s/m on the left hand): "
                 "least squares on the perturbed hand's lateral velocity")
    ctx.save_figure(fig, "fit")
