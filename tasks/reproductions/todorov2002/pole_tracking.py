"""Todorov & Jordan 2002, Sim 9 (Fig. 6d–e): sinusoid tracking on the telescopic pole (M = 2):
the response to a perturbation, and the relative phase of the joints. Plant: :mod:`.pole`.

Choices (where the paper leaves a number open; each is a module constant):

* Target 0.6 + 0.1·sin(2π f t) m at every step k = 1..500 (P = 500), f = 1.5–4 Hz in 0.1-Hz
  steps; relative phase as in the Fig. 6e caption (first and last cycle discarded; for each
  local minimum of X1 + X2 the nearest local minimum of X1; 360°·Δt·f, wrapped to ±180°),
  pooled over trials; circular mean and circular s.d. √(−2 ln R)
  (:func:`mjofc.tasks.analysis.stats.circular_mean_sd`).
* Perturbation at f = 2 Hz, t = 2.5 s: N(0, 30²) per control for one step, in T&J's units,
  i.e. a 30-N s.d. jump of each element's force (30 / 0.221 = 136 N on our ``ctrl``), added
  after the motor noise and unknown to the estimator (the ``disturbance`` of
  :func:`mjofc.controllers.linear_sim.simulate`); deviation = perturbed − unperturbed trial on
  common random numbers, RMS over trials, peak over the 500 ms after the kick. (Its ratio
  intermediate/end effector does not depend on the kick's scale.)
* Beside the trials' phase, the exact phase of the mean path (:func:`mean_path_phase`,
  ``mean_path_phase_deg``): the transition is where X1's mean oscillation shrinks to a few
  millimetres and changes sign (an anti-resonance of X1; 2.5 mm at 2.9 Hz against 95 mm at
  1.5 Hz), so the trials' minima of a nearly still X1 scatter there.
* Criteria (the paper prints no numbers): in phase is |phase| < 45°, anti-phase |phase| > 135°
  (nearer the mode than the quadrature ±90°); a "fairly sharp" transition spans at most 0.5 Hz,
  a fifth of the 1.5–4-Hz range; "the phase fluctuations increased" when the largest circular
  s.d. lies in the transition and exceeds each end's by more than 3 s.e. (a bootstrap over whole
  trials, whose minima are not independent); the perturbation claim compares the peak RMS
  deviations by more than 3 s.e. (:mod:`.criteria`).
"""

from __future__ import annotations

import numpy as np

from ....controllers.linear_sim import simulate
from ...analysis.stats import circular_mean_sd
from ...outputs.executor import run_map
from .. import paper, reproduction
from .criteria import Z, exceeds, se_of_mean
from .figures_pole import plot_sim9
from .pole import DT, EFFORT_R, level_rows, pole, processes, solve

# --- parameters (Suppl. §3; choices in the module docstring) -------------------------------
SIN_CENTER, SIN_AMPLITUDE, SIN_STEPS = 0.6, 0.1, 500
FREQS = tuple(np.round(np.arange(1.5, 4.0001, 0.1), 2))
FREQS_QUICK = tuple(np.round(np.arange(1.5, 4.0001, 0.25), 2))
KICK_FREQ, KICK_TIME, KICK_FORCE_SD, KICK_WINDOW = 2.0, 2.5, 30.0, 0.5   # Hz, s, N, s
BOOTSTRAP = 200                        # resamples of the trials for the s.e. of a circular s.d.
IN_PHASE, ANTI_PHASE = 45.0, 135.0     # |phase| nearer 0° (180°) than the quadrature ±90°
SHARP_HZ = 0.5                         # "fairly sharp": a fifth of the 1.5–4-Hz range


# --- build and solve -----------------------------------------------------------------------
def sinusoid_policy(freq: float, M: int = 2):
    """Optimal controller for tracking 0.6 + 0.1 sin(2π f t) m with the end effector, a target at
    each of 500 steps (weight 1/(P + 2), P = 500), no stopping."""
    reach = pole(M)
    lqg = reach.lqg
    N = SIN_STEPS + 1
    Q = np.zeros((N, lqg.n, lqg.n))
    w = 1.0 / (SIN_STEPS + 2)
    for k in range(1, N):
        E = lqg.error("hand_pos", SIN_CENTER + SIN_AMPLITUDE * np.sin(2 * np.pi * freq * k * DT), [2])
        Q[k] = w * E.T @ E
    prob = lqg.problem(Q, EFFORT_R / N * np.eye(lqg.m))
    return solve(prob, prob.Q, rtol=1e-12), reach


# --- measure -------------------------------------------------------------------------------
def _local_minima(a: np.ndarray) -> np.ndarray:
    return np.flatnonzero((a[1:-1] < a[:-2]) & (a[1:-1] < a[2:])) + 1


def relative_phase(x1: np.ndarray, ee: np.ndarray, freq: float, dt: float = DT) -> np.ndarray:
    """Fig. 6e caption: for each local minimum of the end effector (first and last cycle
    discarded), the nearest local minimum of X1; phase 360°·(t_X1 − t_ee)·f wrapped to ±180°.
    x1, ee (trials, N). Returns all phases (degrees), pooled over trials."""
    N = ee.shape[1]
    period = 1.0 / freq
    t = np.arange(N) * dt
    out = []
    for a, b in zip(x1, ee):
        mb = _local_minima(b)
        mb = mb[(t[mb] >= period) & (t[mb] <= t[-1] - period)]
        ma = _local_minima(a)
        if len(ma) == 0 or len(mb) == 0:
            continue
        j = ma[np.abs(ma[None, :] - mb[:, None]).argmin(axis=1)]
        out.append((360.0 * (j - mb) * dt * freq + 180.0) % 360.0 - 180.0)
    return np.concatenate(out) if out else np.zeros(0)


def mean_path_phase(x1, ee, freq: float) -> float:
    """Lag (deg, ±180) of the mean X1 oscillation behind the mean end effector's at ``freq``
    (the sign of :func:`relative_phase`): minus the angle of the ratio of their Fourier
    components at f over the samples given (whole cycles, Δt = DT). Exact and noise-free: the
    phase of the mean response, about which the trial-by-trial minima of Fig. 6e's method
    fluctuate."""
    w = np.exp(-2j * np.pi * freq * DT * np.arange(len(x1)))
    a1, ae = (np.asarray(x1, float) - np.mean(x1)) @ w, (np.asarray(ee, float) - np.mean(ee)) @ w
    return float(-np.degrees(np.angle(a1 / ae)))


def _phase_point(args) -> dict:
    freq, trials, seed = args
    pol, reach = sinusoid_policy(freq)
    E = level_rows(reach.lqg, 2)
    sim = simulate(pol, trials, np.random.default_rng(seed))
    x1, ee = sim.x @ E["Jnt"][0], sim.x @ E["Trj"][0]
    per_trial = [relative_phase(x1[k:k + 1], ee[k:k + 1], freq) for k in range(trials)]
    ph = np.concatenate(per_trial)              # = relative_phase(x1, ee, freq), pooled over trials
    mean, sd = circular_mean_sd(ph)
    # s.e. of the circular s.d. by resampling whole trials (a trial's minima are not independent)
    rng = np.random.default_rng(list(seed) + [1])
    boot = [circular_mean_sd(np.concatenate([per_trial[k] for k in rng.integers(0, trials, trials)]))[1]
            for _ in range(BOOTSTRAP)]
    x1m, eem = (pol.x_mean @ E["Jnt"][0])[100:400], (pol.x_mean @ E["Trj"][0])[100:400]
    return {"freq": float(freq), "phase": mean, "sd": sd, "sd_se": float(np.std(boot, ddof=1)), "n": int(len(ph)),
            "amp_x1": float(np.ptp(x1m)), "amp_ee": float(np.ptp(eem)),
            "mean_phase": mean_path_phase(x1m, eem, freq)}


def force_kick_on_ctrl(lqg) -> float:
    """Factor from a force jump (T&J's u, N) to our ``ctrl`` (N): 1 / (1 − e^{−Δt/τ}), read from
    the model's B (the activation rows of B are 1 − e^{−Δt/τ})."""
    act = lqg.blocks["act"]
    g = np.diag(lqg.B[act])
    if not np.allclose(g, g[0]):
        raise ValueError("the actuators have different filter gains")
    return float(1.0 / g[0])


def kick_disturbance(policy, step: int, kicks: np.ndarray) -> np.ndarray:
    """The state disturbance (trials, N-1, n) of command kicks ``kicks`` (trials, m) at control
    step ``step``: B·kick added to x[step + 1] (for :func:`~mjofc.controllers.linear_sim.simulate`)."""
    prob = policy.problem
    w = np.zeros((kicks.shape[0], prob.N - 1, prob.n))
    w[:, step] = kicks @ prob.B.T
    return w


# --- reproduction --------------------------------------------------------------------------
@reproduction("todorov2002-sim9", title="Sinusoid tracking: perturbations and phase modes (Sim 9, Fig. 6d–e)",
              source="Todorov & Jordan 2002, Fig. 6d–e, main text; Suppl. §3", trials=100)
def sim9(ctx):
    freqs = FREQS_QUICK if ctx.quick else FREQS
    jobs = [(float(f), ctx.trials, [ctx.seed, 9, i]) for i, f in enumerate(freqs)]
    pts = run_map(_phase_point, jobs, label="sim9 freq", processes=processes(ctx))
    metrics = {"freqs_hz": [p["freq"] for p in pts], "relative_phase_deg": [p["phase"] for p in pts],
               "phase_sd_deg": [p["sd"] for p in pts], "phase_sd_se_deg": [p["sd_se"] for p in pts],
               "n_minima": [p["n"] for p in pts],
               "mean_amplitude_x1_m": [p["amp_x1"] for p in pts], "mean_amplitude_ee_m": [p["amp_ee"] for p in pts],
               "mean_path_phase_deg": [p["mean_phase"] for p in pts]}
    # perturbation test
    pol, reach = sinusoid_policy(KICK_FREQ)
    E = level_rows(reach.lqg, 2)
    step = int(round(KICK_TIME / DT))
    scale = force_kick_on_ctrl(reach.lqg)
    kicks = ctx.rng(1).standard_normal((ctx.trials, pol.problem.m)) * KICK_FORCE_SD * scale
    # the same noise draws with and without the kick (common random numbers)
    xu = simulate(pol, ctx.trials, ctx.rng(2)).x
    xp = simulate(pol, ctx.trials, ctx.rng(2), disturbance=kick_disturbance(pol, step, kicks)).x
    d1 = (xp - xu) @ E["Jnt"][0]
    de = (xp - xu) @ E["Trj"][0]
    win = slice(step + 1, step + 1 + int(round(KICK_WINDOW / DT)))
    rms1, rmse = np.sqrt((d1 ** 2).mean(0)), np.sqrt((de ** 2).mean(0))
    metrics["perturbation_dev_intermediate_m"] = float(rms1[win].max())
    metrics["perturbation_dev_end_effector_m"] = float(rmse[win].max())
    # s.e. of each peak RMS at its time: s.e.(rms²)/(2 rms) (delta method over trials)
    k1, ke = win.start + int(np.argmax(rms1[win])), win.start + int(np.argmax(rmse[win]))
    metrics["perturbation_dev_intermediate_se_m"] = se_of_mean(d1[:, k1] ** 2) / (2 * rms1[k1])
    metrics["perturbation_dev_end_effector_se_m"] = se_of_mean(de[:, ke] ** 2) / (2 * rmse[ke])
    metrics["perturbation_dev_end_effector_after_window_m"] = float(rmse[win.stop])
    metrics["perturbation_ctrl_sd_N"] = KICK_FORCE_SD * scale
    t = np.arange(pol.N) * DT
    sample = (xp[:5] @ E["Jnt"][0], xu @ E["Jnt"][0], xp[:5] @ E["Trj"][0], xu @ E["Trj"][0])
    fig = plot_sim9(t, metrics["perturbation_dev_intermediate_m"], metrics["perturbation_dev_end_effector_m"],
                    sample, metrics["freqs_hz"], metrics["relative_phase_deg"], metrics["phase_sd_deg"],
                    metrics["mean_amplitude_x1_m"], metrics["mean_amplitude_ee_m"], metrics["mean_path_phase_deg"],
                    kick_time=KICK_TIME, kick_freq=KICK_FREQ)
    ctx.save_figure(fig, "sim9")

    f = np.array(metrics["freqs_hz"])
    ph, sd = np.abs(np.array(metrics["relative_phase_deg"])), np.array(metrics["phase_sd_deg"])
    sd_se = np.array(metrics["phase_sd_se_deg"])
    low, high = f <= f[0] + 0.2 * (f[-1] - f[0]) + 1e-9, f >= f[-1] - 0.2 * (f[-1] - f[0]) - 1e-9
    below = np.flatnonzero(np.cumprod(ph < IN_PHASE))                 # leading run in phase
    above = np.flatnonzero(np.cumprod((ph > ANTI_PHASE)[::-1]))       # trailing run anti-phase
    f_lo = f[below[-1]] if len(below) else np.nan
    f_hi = f[::-1][above[-1]] if len(above) else np.nan
    sharp = bool(np.isfinite(f_lo) and np.isfinite(f_hi) and 0 < f_hi - f_lo <= SHARP_HZ + 1e-9)
    jmax = int(np.argmax(sd))
    band = (f >= f_lo - 1e-9) & (f <= f_hi + 1e-9) if sharp else np.zeros(len(f), bool)
    # the transition's largest s.d. against each end's mean s.d., in standard errors
    z_end = [(sd[jmax] - sd[e].mean()) / np.hypot(sd_se[jmax], np.sqrt((sd_se[e] ** 2).sum()) / e.sum())
             for e in (low, high)]
    fluct = bool(band[jmax] and all(z > Z for z in z_end))
    metrics["transition_hz"] = [float(f_lo), float(f_hi)]
    d1m, dem = metrics["perturbation_dev_intermediate_m"], metrics["perturbation_dev_end_effector_m"]
    se_d = float(np.hypot(metrics["perturbation_dev_intermediate_se_m"], metrics["perturbation_dev_end_effector_se_m"]))
    where = "Fig. 6e; main text; Suppl. Notes §3 (Sim 9)"
    modes = "We found two preferred modes—in phase and 180° out of phase, with a fairly sharp transition between them."
    quad = f"in phase: |phase| < {IN_PHASE:g}°, anti-phase: |phase| > {ANTI_PHASE:g}° (nearer the mode than quadrature)"
    claims = [
        paper("after the perturbation the intermediate point deviates more than the end effector",
              exceeds(d1m - dem, se_d),
              f"peak RMS deviation X1 {d1m * 100:.2f} cm vs end effector {dem * 100:.2f} cm (ratio {d1m / dem:.1f}, "
              f"{(d1m - dem) / se_d:.0f} s.e.); end effector {metrics['perturbation_dev_end_effector_after_window_m'] * 100:.3f} "
              f"cm {KICK_WINDOW:g} s after the kick",
              quote="The perturbation caused large changes in the trajectory of the intermediate point, whereas the "
                    "end-effector trajectory quickly returned to the specified sinusoid.",
              where="Fig. 6d; main text; Suppl. Notes §3 (Sim 9)",
              criterion=f"the difference of the peak RMS deviations in the {KICK_WINDOW:g} s after the kick exceeds "
                        f"{Z:g} standard errors over the {ctx.trials} trials (delta method)"),
        paper("relative phase in phase at low and 180° out of phase at high frequencies",
              bool(np.all(ph[low] < IN_PHASE) and np.all(ph[high] > ANTI_PHASE)),
              f"|phase| {ph[low].max():.0f}° max at {f[low].min():g}–{f[low].max():g} Hz, "
              f"{ph[high].min():.0f}° min at {f[high].min():g}–{f[high].max():g} Hz",
              quote=modes, where=where,
              criterion=f"{quad}, at every frequency of the lowest and of the highest fifth of 1.5–4 Hz"),
        paper(f"fairly sharp transition: from in phase to anti-phase within {SHARP_HZ:g} Hz", sharp,
              f"last in-phase {f_lo:g} Hz, first anti-phase {f_hi:g} Hz",
              quote=modes, where=where,
              criterion=f"{quad}; every frequency below the transition in phase, every one above anti-phase, "
                        f"the transition at most {SHARP_HZ:g} Hz wide (a fifth of the 2.5-Hz range)"),
        paper("larger phase fluctuations in the transition", fluct,
              f"max circular s.d. {sd[jmax]:.0f}° ± {sd_se[jmax]:.0f}° at {f[jmax]:g} Hz (transition "
              f"{f_lo:g}–{f_hi:g} Hz); low-end mean {sd[low].mean():.0f}°, high-end mean {sd[high].mean():.0f}° "
              f"({z_end[0]:.0f} and {z_end[1]:.0f} s.e. below)",
              quote="In the transition region, the phase fluctuations increased.", where=where,
              criterion=f"the largest circular s.d. over frequencies lies in the transition band (last in-phase to "
                        f"first anti-phase frequency) and exceeds the mean s.d. of each end fifth by more than {Z:g} "
                        f"standard errors (bootstrap over trials, {BOOTSTRAP} resamples)"),
    ]
    return metrics, claims
