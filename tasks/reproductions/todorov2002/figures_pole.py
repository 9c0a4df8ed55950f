"""The figures of Todorov & Jordan 2002's telescopic-pole simulations (Fig. 6, Sims 7–10):
functions of the measured arrays that return a matplotlib figure (the reproductions save it)."""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib.pyplot as plt
    return plt


def plot_sim7(st3, rank10, syn10, M_plant, dt, target_times, target_offsets, rank_rtol):
    """Sim 7 (Fig. 6a–b): M = 3 means and 95 % bands (``st3`` of :func:`.pole_synergies.joint_stats`),
    the M = 10 synergy count over time and the synergies (actuator weights)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), gridspec_kw=dict(width_ratios=[1.2, 1, 1.2]))
    t = np.arange(st3["ee_mean"].shape[0]) * dt * 1000
    ax = axes[0]
    colors = ("tab:blue", "tab:orange", "tab:green")
    for k in range(3):
        m, s = st3["jnt_mean"][:, k], st3["jnt_sd"][:, k]
        ax.plot(t, m, color=colors[k], lw=2, label=f"$X_{k + 1}$")
        ax.fill_between(t, m - 1.96 * s, m + 1.96 * s, color=colors[k], alpha=0.25)
    m, s = st3["ee_mean"], st3["ee_sd"]
    ax.plot(t, m, color="k", lw=2, label="end effector")
    ax.fill_between(t, m - 1.96 * s, m + 1.96 * s, color="k", alpha=0.2)
    P = 0.3 * st3["jnt_mean"].shape[1]
    ax.plot(np.array(target_times) * 1000, P + np.array(target_offsets), "rs", ms=6, label="targets")
    ax.set_xlabel("time (ms)"), ax.set_ylabel("length / height (m)")
    ax.set_title(f"a: M = 3, means and 95 % bands of {st3['trials']} trials ({M_plant} plant)", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1]
    ax.step(t[:-1], rank10, where="post", color="k")
    for s_ in target_times:
        ax.axvline(s_ * 1000, color="r", ls=":", lw=1)
    ax.set_ylim(-0.2, 5), ax.set_xlabel("time (ms)"), ax.set_ylabel("rank of $L_t$ (synergies)")
    ax.set_title(f"b: M = 10, number of synergies (tol {rank_rtol:g}·max σ)", fontsize=10)
    ax = axes[2]
    r = syn10.shape[2]
    img = np.concatenate([syn10[:, :, j].T for j in range(r)], axis=0)
    ax.imshow(img, aspect="auto", cmap="gray_r", extent=[0, t[-2], img.shape[0], 0], interpolation="nearest")
    for j in range(1, r):
        ax.axhline(j * syn10.shape[1], color="tab:red", lw=1)
    ax.set_xlabel("time (ms)"), ax.set_ylabel("synergy 1 … %d (19 actuator weights each)" % r)
    ax.set_title("b: |singular vectors| of $L_t$", fontsize=10)
    fig.suptitle("Sim 7 (Fig. 6a, b): telescopic pole, four targets")
    return fig


def plot_sim8(var_cm, sweep, levels):
    """Sim 8 (Fig. 6c, 6f right): variability by index and level (cm), the cost ratio and the
    observed / reshuffled end-effector variance against M (``sweep``: one dict per M)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), layout="constrained")
    ax = axes[0]
    x = np.arange(5)
    for i, name in enumerate(levels):
        ax.plot(x, var_cm[i], "o-", label=f"index = {name}")
    for j in range(5):
        i = int(np.argmin(var_cm[:, j]))
        ax.plot(j, var_cm[i, j], "ko", mfc="none", ms=12)
    ax.set_xticks(x, levels), ax.set_yscale("log"), ax.set_xlabel("level of description")
    ax.set_ylabel("variability (cm; kinetic levels converted)"), ax.legend(fontsize=7)
    ax.set_title("c: M = 2, variability by index (○ = minimum per level)", fontsize=10)
    Ms = [s["M"] for s in sweep]
    ax = axes[1]
    ax.plot(Ms, [s["cost_optimal"] / s["cost_tracking"] for s in sweep], "ko-", label="tracker of the literal targets")
    ax.plot(Ms, [s["cost_optimal"] / s["cost_tracking_matched"] for s in sweep], "s--", color="0.5",
            label="tracker whose mean matches the optimal mean\n(costs about the same: the literal tracker's\n"
                  "fall is its mean mismatch)")
    ax.plot([1, 20], [0.9, 0.22], "r^", label="paper (M = 1, 20)")
    ax.set_xlabel("M"), ax.set_ylabel("cost optimal / cost joint tracking")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax.set_title("Sim 8 (main text): cost ratio against M", fontsize=10)
    ax = axes[2]
    ax.plot(Ms, [1e4 * s["observed"] for s in sweep], "ko-", label="observed")
    ax.plot(Ms, [1e4 * s["reshuffled"] for s in sweep], "o--", color="0.5", label="reshuffled")
    ax.set_xlabel("M"), ax.set_ylabel("end-effector variance (cm²)"), ax.legend(fontsize=8)
    ax.set_title("f (right): redundancy exploitation vs M", fontsize=10)
    fig.suptitle("Sim 8 (Fig. 6c, 6f right): controlled parameters and mechanical complexity (exact moments)")
    return fig


def plot_sim9(t, dev1, deve, sample, freqs, phase, sd, amp_x1, amp_ee, mean_phase, *, kick_time, kick_freq):
    """Sim 9 (Fig. 6d–e): perturbed trials around the kick (``sample`` = X1 perturbed, unperturbed,
    end effector perturbed, unperturbed; (trials, N)) and the relative phase against frequency."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), layout="constrained")
    ax = axes[0]
    (x1p, x1u, eep, eeu) = sample
    for i in range(min(5, x1p.shape[0])):
        ax.plot(t, x1p[i], color="tab:blue", lw=0.8, alpha=0.8)
        ax.plot(t, eep[i], color="k", lw=0.8, alpha=0.8)
    ax.plot(t, x1u.mean(0), color="tab:blue", ls="--", lw=1, label="$X_1$ (unperturbed mean)")
    ax.plot(t, eeu.mean(0), color="k", ls="--", lw=1, label="end effector (unperturbed mean)")
    ax.axvline(kick_time, color="r", ls=":")
    ax.set_xlim(kick_time - 0.5, kick_time + 1.0), ax.set_xlabel("time (s)"), ax.set_ylabel("m")
    ax.set_title(f"d: kick at {kick_time} s ({kick_freq:g} Hz), {min(5, x1p.shape[0])} of {x1u.shape[0]} trials; "
                 f"peak RMS deviation\nX1 {dev1 * 100:.1f} cm, EE {deve * 100:.1f} cm (solid: perturbed)", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    ax = axes[1]
    shown = (np.asarray(phase) + 90.0) % 360.0 - 90.0        # −90..270°: 0° and 180° both interior
    ax.errorbar(freqs, shown, yerr=sd, fmt="ko-", ms=3, capsize=2, label=f"{x1u.shape[0]} trials (Fig. 6e method)")
    ax.plot(freqs, (np.asarray(mean_phase) + 90.0) % 360.0 - 90.0, "--", color="tab:red", lw=1,
            label="mean path (Fourier phase)")
    ax.set_xlabel("frequency (Hz)"), ax.set_ylabel("relative phase of $X_1$ vs $X_1 + X_2$ (deg)")
    # the whole error bars on the axis: −90..270° widened where a bar reaches beyond
    lo = min(-90.0, float(np.min(shown - np.asarray(sd))) - 10.0)
    hi = max(270.0, float(np.max(shown + np.asarray(sd))) + 10.0)
    ax.set_ylim(lo, hi), ax.set_yticks(np.arange(90.0 * np.ceil(lo / 90.0), hi + 1e-9, 90.0))
    for v in (0, 180):
        ax.axhline(v, color="0.7", lw=0.5)
    ax.set_title("e: relative phase (circular mean ± circular s.d.); right axis: the mean\n"
                 "peak-to-peak amplitudes (the phase of a joint that hardly moves is ill-defined)", fontsize=9)
    amp = ax.twinx()   # the phase of a joint that hardly moves is ill-defined: show how much it moves
    amp.semilogy(freqs, 1e3 * np.asarray(amp_x1), "s-", color="tab:blue", ms=2.5, lw=0.8, alpha=0.6, label="$X_1$")
    amp.semilogy(freqs, 1e3 * np.asarray(amp_ee), "^-", color="0.5", ms=2.5, lw=0.8, alpha=0.6, label="end effector")
    amp.set_ylabel("mean peak-to-peak amplitude (mm)")
    ax.set_zorder(amp.get_zorder() + 1), ax.patch.set_visible(False)  # the phases drawn over the amplitudes
    h0, l0 = ax.get_legend_handles_labels()
    h1, l1 = amp.get_legend_handles_labels()
    ax.legend(h0 + h1, l0 + [f"amplitude: {x}" for x in l1], fontsize=7, loc="upper center",
              bbox_to_anchor=(0.5, -0.13), ncol=2)
    fig.suptitle("Sim 9 (Fig. 6d, e): sinusoid tracking, M = 2")
    return fig


def plot_sim10(marks, cost, cost_opt, obs, resh, obs_opt, resh_opt, half_at, *, runs=None, trials=None):
    """Sim 10 (Fig. 6f left): the cost of the best law so far and its observed / reshuffled
    end-effector variance against the number of evaluations (``runs`` learning runs averaged,
    ``trials`` trials per evaluation); ``half_at``: the first evaluation where the gap reaches
    half the optimal law's (None: never)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.0), layout="constrained")
    axes[0].plot(marks, cost, "k-", label="best law so far (mean of the runs)")
    axes[0].axhline(cost_opt, color="r", ls="--", label="optimal law")
    axes[0].set_xlabel("evaluations"), axes[0].set_ylabel("cost of the best law so far")
    axes[1].plot(marks, 1e4 * obs, "k-", label="observed")
    axes[1].plot(marks, 1e4 * resh, "--", color="0.5", label="reshuffled")
    axes[1].axhline(1e4 * obs_opt, color="r", lw=1, label="optimal law: observed")
    axes[1].axhline(1e4 * resh_opt, color="r", lw=1, ls="--", label="optimal law: reshuffled")
    if half_at is not None:
        j = int(np.argmin(np.abs(np.asarray(marks) - half_at)))
        lo, hi = 1e4 * obs[j], 1e4 * resh[j]
        for ax in axes:
            ax.axvline(half_at, color="tab:blue", ls=":", lw=1.5)
        # the gap itself, where it first reaches half the optimal law's (often the first evaluation)
        axes[1].plot([half_at, half_at], [lo, hi], "-", color="tab:blue", lw=3, solid_capstyle="butt",
                     label="observed–reshuffled gap where it first reaches half the optimal law's")
        axes[1].annotate(f"gap ≥ half the optimal\nlaw's at evaluation {half_at}", xy=(half_at, 0.5 * (lo + hi)),
                         xytext=(40, 0), textcoords="offset points", va="center", fontsize=8, color="tab:blue",
                         arrowprops=dict(arrowstyle="->", color="tab:blue"))
    axes[1].set_xlabel("evaluations"), axes[1].set_ylabel("end-effector variance (cm²)")
    for ax in axes:  # legends below the panels: they never cover the curves
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    cond = ", ".join(x for x in (f"{runs} runs averaged" if runs else "",
                                 f"{trials} trials per evaluation" if trials else "") if x)
    fig.suptitle("Sim 10 (Fig. 6f left): learning a postural feedback law by Nelder–Mead" + (f" ({cond})" if cond else ""))
    return fig
