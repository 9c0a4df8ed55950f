"""Todorov & Jordan 2002, Fig. 2b: sensitivity analysis of the Intercept model (Sim 2).

Each parameter of :func:`.fig1_sims12.final_point_task` is varied linearly, one at a time (Fig. 2
caption), about the Sim 2 values (:mod:`.params`); at each setting the bias, aspect ratio and
mean s.d. of the final positions are measured; a trend is Spearman's ρ over the settings.
"""

from __future__ import annotations

import numpy as np

from ...analysis.stats import spearman
from ...outputs.executor import run_map
from .. import Claim, reproduction
from .fig1_sims12 import run_final_point
from .figures import plot_fig2b
from .params import DT

# --- parameters (Fig. 2 caption; the ranges about the Sim 2 values) ------------------------
SWEEP = {
    "motor_noise": ("sigma_u", np.round(np.linspace(0.1, 0.7, 7), 6)),
    "sensory_noise": ("sigma_s", np.round(np.linspace(0.1, 0.7, 7), 6)),
    "delay_ms": ("delay_ms", np.arange(20, 81, 10)),
    "effort": ("r", np.round(np.linspace(0.0005, 0.004, 8), 7)),
    "movement_time_ms": ("mt_ms", np.arange(410, 591, 30)),
}
TREND = 0.8   # |Spearman ρ| of a claimed monotone trend (see the claims)


def _sweep_point(args):
    """One Fig. 2b setting: solve the intercept task and run it (module level: picklable)."""
    key, value, trials, seed = args
    params = {}
    if key == "delay_ms":
        params["delay_steps"] = int(round(value / (DT * 1000))) - 1  # one step is implicit
    elif key == "mt_ms":
        params["n_steps"] = int(round(value / (DT * 1000)))
    else:
        params[key] = float(value)
    *_, stats = run_final_point("intercept", trials, np.random.default_rng(seed), **params)
    return stats


@reproduction("todorov2002-fig2b", title="Sensitivity analysis of the Intercept model (Fig. 2b)",
              source="Todorov & Jordan 2002, Fig. 2b and main text", trials=5000)
def fig2b(ctx):
    jobs = [(k, v, ctx.trials, [ctx.seed, i, j])
            for i, (name, (k, vals)) in enumerate(SWEEP.items()) for j, v in enumerate(vals)]
    stats = iter(run_map(_sweep_point, jobs, label="fig2b", processes=None if not ctx.quick else 1))
    metrics, trends = {}, {}
    for name, (_, vals) in SWEEP.items():
        rows = [next(stats) for _ in vals]
        metrics[f"{name}_values"] = [float(v) for v in vals]
        for q in ("bias", "aspect_ratio", "mean_sd"):
            metrics[f"{q}_vs_{name}"] = [r[q] for r in rows]
            trends[(q, name)] = spearman(vals, metrics[f"{q}_vs_{name}"]).rho
    metrics["trend_spearman"] = {f"{q}_vs_{name}": v for (q, name), v in trends.items()}
    ctx.save_figure(plot_fig2b(metrics, list(SWEEP), ctx.trials), "fig2b")

    # Spearman > 0.8 over 7–8 settings: a monotone trend that sampling noise at 5,000 trials
    # (about 1 % relative s.e. on each s.d.) cannot produce by chance.
    def rises(q, name):
        return trends[(q, name)] > TREND

    def falls(q, name):
        return trends[(q, name)] < -TREND

    def det(*keys):
        return ", ".join(f"{q} vs {n}: rho={trends[(q, n)]:+.2f}" for q, n in keys)

    claims = [
        Claim("aspect ratio > 1 for every setting (the basic effect is robust)",
              all(min(metrics[f"aspect_ratio_vs_{n}"]) > 1 for n in SWEEP),
              f"min {min(min(metrics[f'aspect_ratio_vs_{n}']) for n in SWEEP):.2f}"),
        Claim("aspect ratio rises with motor noise", rises("aspect_ratio", "motor_noise"), det(("aspect_ratio", "motor_noise"))),
        Claim("aspect ratio falls with sensory noise", falls("aspect_ratio", "sensory_noise"), det(("aspect_ratio", "sensory_noise"))),
        Claim("aspect ratio rises with movement time", rises("aspect_ratio", "movement_time_ms"), det(("aspect_ratio", "movement_time_ms"))),
        Claim("aspect ratio falls with the effort penalty", falls("aspect_ratio", "effort"), det(("aspect_ratio", "effort"))),
        Claim("bias and variability fall with movement time",
              falls("bias", "movement_time_ms") and falls("mean_sd", "movement_time_ms"),
              det(("bias", "movement_time_ms"), ("mean_sd", "movement_time_ms"))),
        Claim("more motor or sensory noise means more overall variability",
              rises("mean_sd", "motor_noise") and rises("mean_sd", "sensory_noise"),
              det(("mean_sd", "motor_noise"), ("mean_sd", "sensory_noise"))),
    ]
    return metrics, claims
