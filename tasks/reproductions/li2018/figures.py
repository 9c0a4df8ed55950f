"""The figures of Li, Mazzoni, Song & Qian 2018 (Figs 1–10) from the reproductions' results.

Each ``plot_*`` takes the context (it saves the figure with ``ctx.save_figure``), the
conditions and the simulated or measured arrays, and the figure's own parameters as arguments.
"""

from __future__ import annotations

import textwrap

import numpy as np

from ...analysis import submovements as sm
from .common import ARM_DISTANCE, DT, ENDPOINT_TIME, F, N_SAMPLES, VISION, Condition, target_position


def _shade_invisible(ax, gates, T):
    for s, a, b in gates:
        if s == VISION:
            ax.axvspan(a, min(b, T), color="0.88", zorder=0)


# --- Figs 1–3 --------------------------------------------------------------------------------
def plot_fig1(ctx, conds, data, t, end, half):
    """Sample paths, mean and 5–95 % band per vision condition, and the 1-s end points."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 5, figsize=(17, 3.9), gridspec_kw={"width_ratios": [1, 1, 1, 1, 1.1]},
                             layout="constrained")
    names = [c.name for c in conds]
    conds = {c.name: c for c in conds}
    k = t <= ENDPOINT_TIME
    for ax, c in zip(axes, names):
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
    axes[4].boxplot([ARM_DISTANCE + end[c] for c in names], tick_labels=[c.capitalize() for c in names],
                    sym="r+", medianprops={"color": "r"}, boxprops={"color": "b"})
    axes[4].set_ylabel("end-point position at 1 s (m)")
    fig.suptitle(f"Fig. 1: four vision conditions, one policy ({data['full']['e'].shape[0]} trials; "
                 f"half path at {1e3 * half:.0f} ms; gray: hand invisible)")
    ctx.save_figure(fig, "fig1")


def plot_fig2(ctx, t, sd_t, half):
    """Positional s.d. against time per vision condition."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = {"full": "tab:blue", "terminal": "tab:orange", "none": "gold", "initial": "tab:purple"}
    for c in ("full", "terminal", "none", "initial"):
        ax.plot(t, 1e2 * sd_t[c], color=colors[c], label=c.capitalize())
    ax.axvline(half, color="0.5", ls=":", lw=1)
    ax.set_xlim(0, ENDPOINT_TIME)
    ax.set_xlabel("time (s)"), ax.set_ylabel("s.d. of hand position (cm)")
    ax.legend()
    ax.set_title(f"Fig. 2: positional s.d. against time\n({ctx.trials} trials per condition; dotted: half path)")
    ctx.save_figure(fig, "fig2")


def plot_fig3(ctx, stop, end, groups, fast_max, slow_min):
    """End-point errors of fast (< ``fast_max`` s) and slow (> ``slow_min`` s) trials, at the
    movement end and at 1 s."""
    import matplotlib.pyplot as plt
    names = list(stop)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharey=True)
    for row, (g, title) in enumerate((("fast", f"fast trials (< {fast_max} s)"),
                                      ("slow", f"slow trials (> {slow_min} s)"))):
        for col, (pts, when) in enumerate(((stop, "at the movement end"), (end, "at 1 s"))):
            ax = axes[row, col]
            vals = [1e2 * pts[c][groups[g][c]] for c in names]
            ax.boxplot(vals, tick_labels=[f"{c.capitalize()}\n(n={len(x)})" for c, x in zip(names, vals)],
                       sym="r+", medianprops={"color": "r"}, boxprops={"color": "b"})
            sds = ", ".join(f"{1e3 * np.std(x / 1e2, ddof=1):.1f}" for x in vals)
            ax.set_title(f"{title}, {when}\ns.d. (mm): {sds}", fontsize=9)
            if col == 0:
                ax.set_ylabel("end-point error (cm)")
    fig.suptitle("Fig. 3: end-point accuracy, fast versus slow trials. Left (the claim): at each trial's movement "
                 "end, the gap shrinks for slow trials;\nright: at 1 s it does not")
    fig.tight_layout()
    ctx.save_figure(fig, "fig3")


# --- Figs 4–6 --------------------------------------------------------------------------------
def plot_jumps(ctx, fig_no, conds, res, end_m):
    """Fig. 4 or 5: positions and velocities per jump condition; the target ends at ``end_m``."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(conds), 2, figsize=(10, 2.2 * len(conds)), sharex=True, layout="constrained")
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
        label = f"no jump\n(target {start:.1f} m)" if not c.jumps else f"jump at {c.jumps[0][0]:.1f} s"
        ax0.set_ylabel(f"{label}\nposition (m)")
        ax1.set_ylabel("velocity (m/s)")
    axes[-1, 0].set_xlabel("time (s)"), axes[-1, 1].set_xlabel("time (s)")
    times = ", ".join(f"{c.jumps[0][0]:.1f}" for c in conds if c.jumps)
    fig.suptitle(f"Fig. {fig_no}: target {ARM_DISTANCE:.1f} m away jumps to {end_m:.1f} m at {times} s; no-jump row: target at "
                 f"{end_m:.1f} m (paper's caption)\n{res[0]['e'].shape[0]} trials per row, one policy (same K, L); "
                 f"green: target")
    ctx.save_figure(fig, f"fig{fig_no}")


def plot_fig6(ctx, conds, res, blind):
    """Fig. 6: jump and no jump inside the ``blind`` window (start, end) s, hand invisible."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(10, 5.5), sharex=True, layout="constrained")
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
            for b in blind:
                ax.axvline(b, color="k", ls=":", lw=1)
        ax0.set_ylabel(f"{'jump' if c.jumps else 'no jump'}\nposition (m)")
        ax1.set_ylabel("velocity (m/s)")
    axes[1, 0].set_xlabel("time (s)"), axes[1, 1].set_xlabel("time (s)")
    fig.suptitle(f"Fig. 6: target {ARM_DISTANCE:g} m away, jump of 0.05 m inside a {1e3 * (blind[1] - blind[0]):.0f}-ms "
                 f"blind window (dotted), hand invisible\n{res[0]['e'].shape[0]} trials per row, one policy; green: target")
    ctx.save_figure(fig, "fig6")


# --- Figs 7–9 --------------------------------------------------------------------------------
def _cond_label(c: Condition) -> str:
    return "no jump" if not c.jumps else f"jump {c.jumps[0][0]:.1f} s"


def plot_fig7(ctx, conds, res, fits):
    """Fig. 7: three single-trial velocity profiles per condition with their submovements."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(conds), 3, figsize=(11, 2.1 * len(conds)), sharex=True, layout="constrained")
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
    fig.suptitle(f"Fig. 7: decomposition at 99 % variance explained, the first 3 of {res[0]['v'].shape[0]} trials per "
                 "far-jump condition of Fig. 4\n(red simulated, blue fit and submovements)")
    ctx.save_figure(fig, "fig7")


def _hist(ax, counts, top, title):
    ax.bar(np.arange(top + 1), np.bincount(counts, minlength=top + 1) / max(len(counts), 1), color="tab:blue")
    ax.set_title(f"{title} (n = {len(counts)})", fontsize=9)
    ax.set_xticks(range(1, top + 1))
    ax.set_xlim(0.4, top + 0.6)


def plot_fig8(ctx, conds, counts, top):
    """Fig. 8: histograms of submovements per trial by jump time."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(conds), figsize=(3 * len(conds), 3), sharey=True)
    for ax, c, n in zip(axes, conds, counts):
        _hist(ax, n, top, _cond_label(c))
        ax.set_xlabel("number of submovements")
    axes[0].set_ylabel("frequency")
    fig.suptitle("Fig. 8: submovements per trial by jump time (far jumps)", y=1.04)
    ctx.save_figure(fig, "fig8")


def plot_fig9(ctx, counts, groups, top, speed_groups):
    """Fig. 9: histograms by movement duration; ``speed_groups`` = (fast below, slow above) s."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(9, 3), sharey=True)
    titles = {"fast": f"fast (< {speed_groups[0]} s)", "medium": f"medium ({speed_groups[0]}–{speed_groups[1]} s)",
              "slow": f"slow (> {speed_groups[1]} s)"}
    for ax, (g, sel) in zip(axes, groups.items()):
        _hist(ax, counts[sel], top, titles[g])
        ax.set_xlabel("number of submovements")
    axes[0].set_ylabel("frequency")
    fig.suptitle("Fig. 9: submovements by movement duration (no-jump trials)", y=1.04)
    ctx.save_figure(fig, "fig9")


# --- Fig. 10 ---------------------------------------------------------------------------------
def plot_fig10(ctx, conds, res, expected, ex, paths, *, jump_times, distance, jump, window, sensitivity=None):
    """Fig. 10: mean paths, mean speed and the corrective distance of the point mass.
    ``paths``: per condition, the hand positions (T, 2) of the Monte-Carlo mean and of the
    expected path; ``ex``: the expected path's measures; ``distance``, ``jump`` (m) and
    ``window`` (s, of the Monte-Carlo averages) for the marks. ``sensitivity``: (label,
    expected paths (T, ≥4) per jump time, their measures) of a sensitivity run, drawn in a
    fourth panel with its shoulders marked."""
    import matplotlib.pyplot as plt
    ratios = [1.2, 1, 1] + ([1] if sensitivity else [])
    fig, axes = plt.subplots(1, len(ratios), figsize=(16 + 5 * bool(sensitivity), 5.0), layout="constrained",
                             gridspec_kw={"width_ratios": ratios})
    colors = dict(zip(jump_times, ("tab:red", "tab:green", "tab:blue")))
    win = res[0]["mean"].shape[0]
    t = np.arange(win) * DT
    for c, r, X, m, (pos_mc, pos_ex) in zip(conds, res, expected, ex, paths):
        tj = c.jumps[0][0]
        col = colors[tj]
        label = f"{int(round(1e3 * tj))} ms" if c.name.startswith("up") else None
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
        axes[0].plot(distance, s * jump, "ko", mfc="none")
    axes[0].plot(distance, 0, "kx")
    # unequal scales: the 0.3-m reach and its ±5-cm corrections would be a flat strip at equal ones
    axes[0].set_xlabel("x (m)"), axes[0].set_ylabel("y (m)")
    axes[0].set_title("(a) mean paths (y axis stretched; ×: first target, o: jumped targets)")
    axes[1].set_xlabel("time (s)"), axes[1].set_ylabel("mean speed (cm/s)")
    axes[1].set_title("(b) mean speed")
    axes[2].set_xlabel("time (s)"), axes[2].set_ylabel("corrective distance (cm)")
    axes[2].set_title("(c) along the jump axis, to the duration criterion")
    for ax in axes[1:3]:
        ax.axvspan(0, window, color="0.92", zorder=0)   # where the Monte-Carlo averages run
    if sensitivity:
        label, s_paths, s_ex = sensitivity
        for tj, X, m in zip(jump_times, s_paths, s_ex):
            sp = np.hypot(X[:, 2], X[:, 3])
            axes[3].plot(np.arange(sp.size) * DT, 1e2 * sp, "-", color=colors[tj],
                         label=f"{int(round(1e3 * tj))} ms: {m['speed_features']} feature(s)")
            for k in m["shoulder_steps"]:
                axes[3].plot(k * DT, 1e2 * sp[k], "o", color=colors[tj], mfc="none")
        axes[3].set_xlabel("time (s)"), axes[3].set_ylabel("mean speed (cm/s)")
        axes[3].set_title(textwrap.fill(f"(d) {label}", 60), fontsize=9)
    for ax in axes:
        ax.legend(fontsize=8)
    times = ", ".join(f"{int(round(1e3 * t))}" for t in jump_times)
    fig.suptitle(f"Fig. 10: hand invisible, the target {distance:g} m away jumps ±{jump:g} m (up, down) at {times} ms; "
                 f"one policy\nsolid = expected path, dotted = mean of {ctx.trials} {ctx.plant}-plant trials over "
                 f"{window} s (grey); printed point-mass parameters: the reach lasts ≈ "
                 f"{max(m['duration_ms'] or 0 for m in ex) / 1e3:.0f} s, not ≈ 1 s (module docstring)")
    ctx.save_figure(fig, "fig10")
