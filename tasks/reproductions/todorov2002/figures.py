"""The figures of Todorov & Jordan 2002's point-mass simulations (Figs. 1–4): functions of the
measured arrays that return a matplotlib figure (the reproductions save it). Lengths in the
panels are in cm unless a label says otherwise."""

from __future__ import annotations

import numpy as np

from .trajectory import ms_of, step_of


def _plt():
    import matplotlib.pyplot as plt
    return plt


# --- panels --------------------------------------------------------------------------------
def ellipse(ax, mean, cov, nsd, **kw):
    """The ``nsd``-s.d. ellipse of a 2-D Gaussian (mean (2,), cov (2, 2))."""
    w, V = np.linalg.eigh(cov)
    th = np.linspace(0, 2 * np.pi, 200)
    pts = mean[:, None] + V @ (nsd * np.sqrt(w)[:, None] * np.vstack([np.cos(th), np.sin(th)]))
    ax.plot(pts[0], pts[1], **kw)


def final_scatter(ax, xf, direction, title, line=None):
    """Final positions xf (trials, 2) in m, their 2-s.d. ellipse, the task-error direction and
    (``line``: a point on it) the zero-error line."""
    ax.plot(xf[:, 0] * 100, xf[:, 1] * 100, ".", ms=2, color="0.55", alpha=0.6)
    mean, cov = xf.mean(0), np.cov(xf.T)
    ellipse(ax, mean * 100, cov * 1e4, 2.0, color="k", lw=2.5)
    span = 4 * np.sqrt(np.linalg.eigvalsh(cov).max()) * 100
    if line is not None:  # the zero-error line of the task
        d = np.array([-direction[1], direction[0]])
        pts = np.outer([-1, 1], d) * span * 1.5 + (line * 100)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:blue", lw=1, label="zero task error")
    te = np.outer([-1, 1], direction) * span + mean * 100
    ax.plot(te[:, 0], te[:, 1], "--", color="tab:red", lw=1.5, label="task-error direction")
    ax.set_aspect("equal", adjustable="datalim")  # equal scales, the box filling its panel
    ax.set_xlabel("$X_1$ (cm)")
    ax.set_ylabel("$X_2$ (cm)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=7)


def paths_panel(ax, cond, start, targets, title, extra=None, sizes=None, n_show=20):
    """``n_show`` paths of a condition (``cond["pos_cm"]``), its mean path, targets (m) and start."""
    pos = cond["pos_cm"]
    for k in range(min(n_show, len(pos))):
        ax.plot(pos[k, :, 0], pos[k, :, 1], color="0.75", lw=0.5)
    ax.plot(*cond["pv"].mean.T, color="k", lw=2)
    if extra is not None:
        ax.plot(extra[:, 0] * 100, extra[:, 1] * 100, "o", mfc="0.6", mec="0.4", ms=5)
    t = np.asarray(targets) * 100
    ax.scatter(t[:, 0], t[:, 1], s=60 if sizes is None else sizes, c="k", zorder=3)
    ax.plot(start[0] * 100, start[1] * 100, "s", color="k", ms=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)"), ax.set_ylabel("y (cm)")
    ax.set_title(title, fontsize=9)


def variance_panel(ax, cond, label, color):
    """The variance along the path of a condition, dots at its via points."""
    pv = cond["pv"]
    k = pv.keep
    ax.plot(pv.s[k] * 100, pv.var[k], color=color, lw=2, label=label)
    ax.plot(pv.s[cond["at_idx"]] * 100, pv.var[cond["at_idx"]], "o", color=color, ms=6)
    ax.set_xlabel("path length (%)"), ax.set_ylabel("positional variance (cm$^2$)")


# --- figures -------------------------------------------------------------------------------
def plot_fig1(finals: dict, p: dict, metrics: dict):
    """Fig. 1: final states of the two laws (``finals[name]`` (trials, 2)); ``p`` the task."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.4), sharex=True, sharey=True)
    probe = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])
    for ax, (name, xf) in zip(axes, finals.items()):
        ax.plot(xf[:2000, 0], xf[:2000, 1], ".", ms=1.5, color="0.7")
        ellipse(ax, np.asarray(p["mean"]), np.eye(2), 1, color="0.4", lw=1, ls=":", label="initial (1 s.d.)")
        ellipse(ax, xf.mean(0), np.cov(xf.T), 1, color="k", lw=2.5, label="final (1 s.d.)")
        ax.plot([-1, 3], [3, -1], color="tab:blue", lw=1, label="$x_1 + x_2 = X^*$")
        e = p["a"] * probe.sum(1) - p["X_star"]
        du = np.repeat(-e[:, None] / 2, 2, 1) if name == "optimal" else p["X_star"] / 2 - p["a"] * probe
        # the effect of the control at four initial states (paper: "scaled by 0.9 for clarity"):
        # from the uncontrolled end state a·x to a·x + 0.9 u
        passive = p["a"] * probe
        ax.plot(probe[:, 0], probe[:, 1], "o", color="tab:red", mfc="none", ms=4, label="probe states x")
        ax.quiver(passive[:, 0], passive[:, 1], 0.9 * du[:, 0], 0.9 * du[:, 1], angles="xy", scale_units="xy",
                  scale=1, color="tab:red", width=0.006, label="control effect: a·x → a·x + 0.9 u")
        ax.set_title(f"{name} law: aspect ratio {metrics[name + '_aspect_ratio']:.2f}")
        ax.set_xlim(-1.5, 3.5), ax.set_ylim(-1.5, 3.5), ax.set_aspect("equal")
        ax.set_xlabel("$x_1$"), ax.set_ylabel("$x_2$")
    axes[0].legend(fontsize=7, loc="upper right")
    n = len(next(iter(finals.values())))
    fig.suptitle(f"Fig. 1: the optimal law lets variability grow in the redundant direction ({n} trials per law; "
                 f"{min(n, 2000)} shown)")
    return fig


def plot_final_point(x, x_mean, pos, dt, xf, direction, scatter_title, title):
    """Sims 1–2 (Fig. 2a): 30 trials' positions x (trials, N, n) with the mean path x_mean
    (N, n) (position indices ``pos``), and the final states xf (trials, 2)."""
    plt = _plt()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.4), layout="constrained")
    t = np.arange(x_mean.shape[0]) * dt * 1000
    for i, c in zip(pos, ("tab:blue", "tab:orange")):
        ax0.plot(t, x[:30, :, i].T * 100, color=c, lw=0.5, alpha=0.5)
        ax0.plot(t, x_mean[:, i] * 100, color=c, lw=2.5, label=f"$X_{i + 1}$ mean")
    ax0.set_xlabel("time (ms)"), ax0.set_ylabel("position (cm)"), ax0.legend(fontsize=8)
    ax0.set_title("30 trials and the mean path")
    final_scatter(ax1, xf, direction, scatter_title, line=np.zeros(2))
    fig.suptitle(title)
    return fig


def plot_fig2b(metrics: dict, names, trials: int):
    """Fig. 2b: bias, aspect ratio and mean s.d. against each swept parameter in ``names``."""
    plt = _plt()
    labels = {"motor_noise": "motor noise $\\sigma_u$", "sensory_noise": "sensory noise $\\sigma_s$",
              "delay_ms": "sensory delay (ms)", "effort": "effort penalty r",
              "movement_time_ms": "movement time (ms)"}
    fig, axes = plt.subplots(3, len(names), figsize=(15, 8), sharey="row", layout="constrained")
    for j, name in enumerate(names):
        x = metrics[f"{name}_values"]
        for i, (q, ylab, scale) in enumerate((("bias", "bias (cm)", 100), ("aspect_ratio", "aspect ratio", 1),
                                              ("mean_sd", "mean s.d. (cm)", 100))):
            ax = axes[i, j]
            ax.plot(x, np.asarray(metrics[f"{q}_vs_{name}"]) * scale, "o-", color="k", ms=4)
            if j == 0:
                ax.set_ylabel(ylab)
            if i == 2:
                ax.set_xlabel(labels[name])
            ax.grid(alpha=0.3)
    fig.suptitle(f"Fig. 2b: intercept task, one parameter at a time ({trials} trials per setting)")
    return fig


def _paths_and_variance():
    """Two wide path panels stacked on the left (equal axes of a long, flat path) and the
    variance profiles on the right, spanning both."""
    plt = _plt()
    fig = plt.figure(figsize=(14, 6.4), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[1.45, 1])
    top = fig.add_subplot(gs[0, 0])
    return fig, [top, fig.add_subplot(gs[1, 0], sharex=top), fig.add_subplot(gs[:, 1])]


def plot_sim3(m, A, B, extra, start, targets, paper_ms, trials, title):
    """Sim 3 (Fig. 3a): conditions A and B (paths, extra targets) and their variance profiles."""
    fig, axes = _paths_and_variance()
    times = ", ".join(f"{t:.0f}" for t in m["passage_times_ms"])
    paths_panel(axes[0], A, start, targets, f"A: passage {times} ms (paper {', '.join(map(str, paper_ms))})")
    paths_panel(axes[1], B, start, targets, "B: 16 extra targets on A's mean path", extra=extra)
    variance_panel(axes[2], A, f"A (modulation {m['modulation_index_A']:.2f})", "k")
    variance_panel(axes[2], B, f"B (modulation {m['modulation_index_B']:.2f})", "tab:gray")
    axes[2].set_ylim(bottom=0)
    axes[2].legend(fontsize=8)
    axes[2].set_title(f"variance along the path ({trials} trials; dots: A's via points)", fontsize=9)
    fig.suptitle(f"{title} ({trials} trials per condition; 20 paths shown)")
    return fig


def plot_sim4(conds, start, targets, conditions, trials):
    """Sim 4 (Fig. 3b): the two small-target conditions' paths and all variance profiles."""
    fig, axes = _paths_and_variance()
    colors = {"1 small": "tab:blue", "2 small": "tab:red", "equal": "0.5"}
    for ax, (name, j) in zip(axes[:2], conditions.items()):
        sizes = np.full(len(targets), 90.0)
        sizes[j] = 25.0
        paths_panel(ax, conds[name], start, targets, f"'{name}': via point {j + 1} small", sizes=sizes)
    for name, cond in conds.items():
        variance_panel(axes[2], cond, name, colors[name])
    axes[2].set_ylim(bottom=0)
    axes[2].legend(fontsize=8)
    axes[2].set_title(f"variance along the path ({trials} trials; dots: via points)", fontsize=9)
    fig.suptitle(f"Sim 4 (Fig. 3b): variance is reduced at the small target and grows elsewhere ({trials} trials per "
                 "condition; 20 paths shown)")
    return fig


def plot_sim5_6(positions: dict, st: dict, metrics: dict, *, release_ms, window_ms, release_at, hand_start):
    """Sims 5–6 (Fig. 4): hand paths (``positions[name]`` (trials, N, 2), m) of the optimal and
    the tracking controller, the exact variance and end-point correlation in the Fig. 4b window
    (``st[name]`` of :func:`.throwing.throw_stats`), the absolute spread, and the tracking-weight
    sweep."""
    plt = _plt()
    k = step_of(release_ms)
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5), gridspec_kw={"wspace": 0.35, "hspace": 0.38})
    axes = axes.ravel()
    colors = {"optimal": "k", "tracking": "tab:red"}
    for ax, (name, pos) in zip(axes[:2], positions.items()):
        for j in range(min(20, pos.shape[0])):
            ax.plot(pos[j, :, 0], pos[j, :, 1], color="0.7", lw=0.6)
            ax.plot(pos[j, k, 0], pos[j, k, 1], ".", color="tab:orange", ms=4)
        ax.plot(*st[name]["mean_pos"].T, color=colors[name], lw=2)
        ax.plot(*release_at, "o", mfc="none", mec="tab:orange", ms=12, label="release region")
        ax.plot(*hand_start, "s", color="k", label="start")
        ax.set_aspect("equal", adjustable="datalim"), ax.set_xlabel("x (m)"), ax.set_ylabel("y (m)")
        ax.set_title(f"{name}: ball error {metrics[f'ball_error_{name}'] * 100:.1f} cm rms = bias "
                     f"{metrics[f'ball_bias_{name}'] * 100:.1f} ⊕ s.d. {metrics[f'ball_sd_{name}'] * 100:.1f} cm\n"
                     "(dots: hand at release)", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    w0, w1 = step_of(window_ms[0]), step_of(window_ms[1])
    t_ms = ms_of(np.arange(w0, w1 + 1))
    for name in st:
        d_ = st[name]["det"][w0:w1 + 1]
        axes[2].plot(t_ms, d_ / d_.max(), color=colors[name], lw=2, label=name)
        axes[3].plot(t_ms, st[name]["corr"][w0:w1 + 1], color=colors[name], lw=2, label=name)
        # absolute: the generalized s.d. det(Σ)^(1/4) (cm) over the whole movement
        axes[4].plot(ms_of(np.arange(len(st[name]["det"]))), 100 * st[name]["det"] ** 0.25,
                     color=colors[name], lw=2, label=name)
    axes[4].axvspan(window_ms[0], window_ms[1], color="0.92", zorder=0, label="Fig. 4b window")
    axes[4].set_ylabel("positional s.d., det(Σ)^(1/4) (cm)")
    axes[4].set_title("absolute spread over the whole movement", fontsize=9)
    for ax in axes[2:5]:
        ax.axvline(release_ms, color="tab:orange", ls="--", lw=1)
        ax.set_xlabel("time (ms)")
        ax.legend(fontsize=8)
    axes[2].set_ylabel("positional variance (det, peak = 1)")
    axes[3].set_ylabel("correlation with end point")
    axes[2].set_title("Fig. 4b: variance, each normalized to its peak in the window (exact)", fontsize=9)
    axes[3].set_title("Fig. 4b: correlation with the end point (exact)", fontsize=9)
    ax = axes[5]
    sc = metrics["tracking_weight_scales"]
    ax.semilogx(sc, metrics["end_var_over_peak_tracking_vs_weight"], "o-", color="tab:red",
                label="tracking end / peak variance")
    ax.axhline(0.1, color="0.5", ls=":", lw=1, label="0.1 (\"near 0\" in the claim)")
    ax.axvline(1.0, color="0.7", lw=6, alpha=0.5, zorder=0, label="printed weight 1/(P + 2)")
    ax.set_xlabel("tracking weight / printed weight"), ax.set_ylabel("end / peak variance (window)")
    ax.set_ylim(0, None)
    tw = ax.twinx()
    tw.semilogx(sc, 100 * np.asarray(metrics["ball_error_tracking_vs_weight"]), "s--", color="0.3",
                label="tracking ball error")
    tw.axhline(100 * metrics["ball_error_optimal"], color="k", lw=1, label="optimal ball error")
    tw.set_ylabel("ball error (cm rms)"), tw.set_ylim(0, None)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = tw.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    ax.set_title("Sim 6 sensitivity: end variance and ball error\nagainst the tracking weight (not in the paper)",
                 fontsize=9)
    n = next(iter(positions.values())).shape[0]
    fig.suptitle(f"Sims 5–6 (Fig. 4): throwing, task-optimal versus trajectory-tracking control ({n} trials per "
                 "controller; 20 paths shown; Fig. 4b panels exact)")
    return fig
