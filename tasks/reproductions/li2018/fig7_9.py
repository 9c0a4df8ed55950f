r"""Li et al. 2018, §2.3, Figs 7–9: minimum-jerk submovements fitted to the single-trial velocity
profiles of one policy (Lee, Port & Georgopoulos 1997).

Choices (the paper leaves them open):

* The trials are those of Fig. 4 (far jumps, same seeds: :func:`.fig4_5.jump_seeds`); each
  single-trial velocity profile is fitted on [0, duration + 40 ms] (the whole window if it never
  settles), sampled every 5 ms (the pulses last ≥ 50 ms; on 150 trials the counts equal those
  of 1-ms sampling), see :mod:`mjofc.tasks.analysis.submovements` for the fitter and the
  variance-explained definition.
* "All velocity profiles we tried … produced multiple submovements" is read through Fig. 8,
  1,000-trial histograms: a one-pulse bin of 0.5 % (5 trials) would not show in them, so the
  claim allows at most that per condition; the counts are reported (default run: 2, 0, 0, 1, 0
  of 1,000 — smooth no-jump or early-jump trials whose single minimum-jerk pulse reaches 99 %).
"""

from __future__ import annotations

import numpy as np

from ...analysis import submovements as sm
from ...outputs.executor import run_map
from .. import Claim, reproduction
from .common import DT, HOLD, durations, fingerprint, fingerprint_claim, ordered, policy, simulate_conditions
from .fig4_5 import JUMP_TIMES, jump_conditions, jump_seeds
from .figures import plot_fig7, plot_fig8, plot_fig9

# --- parameters (Li et al. 2018, §2.3; choices in the module docstring) ----------------------
VAF = 0.99                     # variance explained by the decomposition (§2.3)
ONE_PULSE_MAX = 0.005          # Fig. 8: a one-pulse bin below 0.5 % does not show (module doc)
SPEED_GROUPS = (0.5, 0.6)      # s: fast < 0.5 ≤ medium ≤ 0.6 < slow (Fig. 9)
FIT_CHUNK = 50                 # trials per decomposition job
FIT_STEP = 5                   # fit on every 5th sample (5 ms; pulses last >= 50 ms)


# --- measure ---------------------------------------------------------------------------------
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
    res = simulate_conditions(pol, conds, ctx.trials, jump_seeds(ctx, "far"), quick=ctx.quick, plant=ctx.plant)

    # measure: decompose every trial, count the submovements per condition and speed group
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

    # plot
    plot_fig7(ctx, conds, res, fits)
    plot_fig8(ctx, conds, counts, top)
    plot_fig9(ctx, counts[0], groups, top, SPEED_GROUPS)

    # claims
    m = metrics["mean_submovements"]
    late, early = [JUMP_TIMES.index(0.3) + 1, JUMP_TIMES.index(0.4) + 1], [0, JUMP_TIMES.index(0.1) + 1]
    g = [metrics[f"mean_submovements_{k}"] for k in ("fast", "medium", "slow")]
    claims = [
        Claim("later jumps (0.3, 0.4 s) need more submovements than no jump or an early (0.1 s) jump",
              min(m[i] for i in late) > max(m[i] for i in early),
              "mean submovements (no jump, 0.1 … 0.4 s): " + ", ".join(f"{x:.2f}" for x in m)),
        Claim("slower no-jump trials need more submovements (fast < medium < slow)",
              None not in g and ordered(g),
              "fast/medium/slow: " + ", ".join("n/a" if x is None else f"{x:.2f}" for x in g)
              + f" (n = {metrics['n_fast']}/{metrics['n_medium']}/{metrics['n_slow']})"),
        Claim("the profiles, no-jump included, need multiple submovements at 99 % variance "
              f"(per condition, at most {ONE_PULSE_MAX:.1%} fitted by one pulse)",
              max(float((c == 1).mean()) for c in counts) <= ONE_PULSE_MAX,
              "profiles fitted by one pulse: " + ", ".join(f"{int((c == 1).sum())}/{c.size}" for c in counts)
              + " (no jump, 0.1 … 0.4 s)"),
        fingerprint_claim([r["fingerprint"] for r in res]),
    ]
    return metrics, claims
