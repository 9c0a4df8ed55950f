"""Todorov & Jordan 2002, Fig. 2b: sensitivity analysis of the Intercept model (Sim 2).

Each parameter of :func:`.fig1_sims12.final_point_task` is varied linearly, one at a time (Fig. 2
caption), about the Sim 2 values (:mod:`.params`); at each setting the bias, aspect ratio and
mean s.d. of the final positions are measured; a trend is Spearman's ρ over the settings, claimed
with p < 0.01 (:mod:`.criteria`).
"""

from __future__ import annotations

import numpy as np

from ...analysis.stats import spearman
from ...outputs.executor import run_map
from .. import paper, reproduction
from .criteria import P_TREND, Z, fmt_p, trend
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
            trends[(q, name)] = spearman(vals, metrics[f"{q}_vs_{name}"])
        metrics[f"log_aspect_ratio_se_vs_{name}"] = [r["log_aspect_ratio_se"] for r in rows]
    metrics["trend_spearman"] = {f"{q}_vs_{name}": v.rho for (q, name), v in trends.items()}
    metrics["trend_spearman_p"] = {f"{q}_vs_{name}": v.p for (q, name), v in trends.items()}
    ctx.save_figure(plot_fig2b(metrics, list(SWEEP), ctx.trials), "fig2b")

    def rises(q, name):
        return trend(*trends[(q, name)], +1)

    def falls(q, name):
        return trend(*trends[(q, name)], -1)

    def det(*keys):
        return ", ".join(f"{q} vs {n}: rho={trends[(q, n)].rho:+.2f} ({fmt_p(trends[(q, n)].p)})" for q, n in keys)

    # z of log(aspect ratio) at every setting (aspect ratio > 1 by more than Z s.e.)
    z_ar = [np.log(a) / se for n in SWEEP
            for a, se in zip(metrics[f"aspect_ratio_vs_{n}"], metrics[f"log_aspect_ratio_se_vs_{n}"])]
    crit = (f"Spearman rho over the {{}} settings of the stated sign with p < {P_TREND:g} "
            f"({ctx.trials} trials per setting)")
    where = "Fig. 2b; main text"
    robust = "note that the basic effect—the aspect ratio being greater than one—is very robust."
    noise = "Increasing either the motor or the sensory noise increases the overall variability (average s.d.)."
    mt = ("The general effect of increased movement time is to improve performance: both bias and overall "
          "variability decrease, while the exploitation of redundancy increases.")
    n_of = {n: len(v) for n, (_, v) in SWEEP.items()}
    claims = [
        paper("aspect ratio > 1 for every setting (the basic effect is robust)",
              all(z > Z for z in z_ar),
              f"min aspect ratio {min(min(metrics[f'aspect_ratio_vs_{n}']) for n in SWEEP):.2f}; "
              f"min z of log aspect ratio {min(z_ar):.0f}",
              quote=robust, where=where,
              criterion=f"at every one of the {len(z_ar)} settings, log aspect ratio exceeds 0 by more than "
                        f"{Z:g} standard errors over the trials (delta method)"),
        paper("aspect ratio rises with motor noise", rises("aspect_ratio", "motor_noise"),
              det(("aspect_ratio", "motor_noise")),
              quote="Increasing the motor noise also increases the aspect ratio", where=where,
              criterion=crit.format(n_of["motor_noise"])),
        paper("aspect ratio falls with sensory noise", falls("aspect_ratio", "sensory_noise"),
              det(("aspect_ratio", "sensory_noise")),
              quote="but increasing the sensory noise has the opposite effect.", where=where,
              criterion=crit.format(n_of["sensory_noise"])),
        paper("sensory delay acts like sensory noise: the aspect ratio falls and the overall variability rises "
              "with delay", falls("aspect_ratio", "delay_ms") and rises("mean_sd", "delay_ms"),
              det(("aspect_ratio", "delay_ms"), ("mean_sd", "delay_ms")),
              quote="The effects of the sensory delay and sensory noise are similar", where=where,
              criterion=crit.format(n_of["delay_ms"]) + " (the signs of the sensory-noise trends: aspect ratio −, "
                                                       "mean s.d. +)"),
        paper("aspect ratio rises with movement time", rises("aspect_ratio", "movement_time_ms"),
              det(("aspect_ratio", "movement_time_ms")), quote=mt, where=where,
              criterion=crit.format(n_of["movement_time_ms"])),
        paper("aspect ratio falls with the effort penalty", falls("aspect_ratio", "effort"),
              det(("aspect_ratio", "effort")),
              quote="increasing R actually decreases the exploitation of redundancy.", where=where,
              criterion=crit.format(n_of["effort"])),
        paper("bias and variability fall with movement time",
              falls("bias", "movement_time_ms") and falls("mean_sd", "movement_time_ms"),
              det(("bias", "movement_time_ms"), ("mean_sd", "movement_time_ms")), quote=mt, where=where,
              criterion=crit.format(n_of["movement_time_ms"])),
        paper("more motor or sensory noise means more overall variability",
              rises("mean_sd", "motor_noise") and rises("mean_sd", "sensory_noise"),
              det(("mean_sd", "motor_noise"), ("mean_sd", "sensory_noise")), quote=noise, where=where,
              criterion=crit.format(n_of["motor_noise"])),
    ]
    return metrics, claims
