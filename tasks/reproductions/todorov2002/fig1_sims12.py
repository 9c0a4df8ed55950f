"""Todorov & Jordan 2002, Fig. 1 and Sims 1–2 (Fig. 2a): mechanical redundancy.

Fig. 1 (main text): a one-step task x_final = a x + u (1 + σ ε), X* = 2, a = σ = 0.8,
x ~ N((1, 1), I); the optimal law against the desired-state law.
Sims 1–2 (Suppl. §3, shared parameters in :mod:`.params`): a 2-D point mass ending anywhere on
a line of sight (Sim 1, aiming), or two 1-D masses ending together (Sim 2, intercept); the
final-state distribution is elongated along the task-irrelevant direction. Movements last
50 time steps (500 ms).

Claims on the Monte Carlo trials hold when the effect exceeds 3 standard errors over the trials
(delta method; :mod:`.criteria`); the two Fig. 1 laws act on the same states and noise draws,
so their differences are paired.
"""

from __future__ import annotations

import numpy as np

from ....controllers.costs import CostBuilder, position_error, stop_error
from ....controllers.delay import augment_delay
from ....controllers.linear_sim import simulate
from ....controllers.lqg import make_problem, solve_finite_horizon
from ....models.linear import tj_point_masses
from .. import check, paper, reproduction
from .criteria import Z, exceeds, log_sd_ratio, se_of_mean, var_difference
from .figures import plot_fig1, plot_final_point
from .params import DELAY_STEPS, DT, EFFORT_R, SIGMA_S, SIGMA_U

# --- parameters (Suppl. §3; Fig. 1 from the main text) -------------------------------------
N_STEPS = 50            # time points (500 ms)
AIM_ANGLE_DEG = -20.0   # Sim 1 line of sight x2 = x1 tan(-20°)
AIM_START = (0.2, 0.2)  # m
INTERCEPT_START = (-0.1, 0.1)  # m, Sim 2
FIG1 = dict(X_star=2.0, a=0.8, sigma=0.8, mean=(1.0, 1.0), n=20_000)


# --- build ---------------------------------------------------------------------------------
def final_point_task(kind: str, *, sigma_u=SIGMA_U, sigma_s=SIGMA_S, delay_steps=DELAY_STEPS,
                     r=EFFORT_R, n_steps=N_STEPS):
    """The LQG problem of Sim 1 (``kind="aiming"``) or Sim 2 (``"intercept"``), delay included.

    Returns (problem, plant, task_direction): ``task_direction`` is the unit vector of final
    positions along which the cost changes (the task-relevant direction).
    """
    if kind == "aiming":
        plant = tj_point_masses(2, sigma_u=sigma_u, sigma_s=sigma_s, motor_noise="circular", dt=DT)
        tan = np.tan(np.deg2rad(AIM_ANGLE_DEG))
        coeff, start = [[tan, -1.0]], AIM_START
    elif kind == "intercept":
        plant = tj_point_masses(2, sigma_u=sigma_u, sigma_s=sigma_s, motor_noise="independent", dt=DT)
        coeff, start = [[1.0, -1.0]], INTERCEPT_START
    else:
        raise ValueError(f"kind must be 'aiming' or 'intercept'; got {kind!r}")
    n, P = plant.n, plant.index["pos"]
    error = np.vstack([position_error(n, P, coefficients=coeff),
                       stop_error(n, plant.index["vel"], plant.index["force"])])
    Q = CostBuilder(n, n_steps).add(-1, error, weight=1 / 3).Q  # 1/(P+2), P = 1
    x1 = np.zeros(n)
    x1[P] = start
    problem = make_problem(plant.A, plant.B, plant.H, Q, r / n_steps * np.eye(2), x1, np.zeros((n, n)),
                           C=plant.C, sensor_cov=plant.sensor_cov)
    direction = np.asarray(coeff[0]) / np.linalg.norm(coeff[0])
    return augment_delay(problem, delay_steps), plant, direction


# --- measure -------------------------------------------------------------------------------
def final_state_stats(xf: np.ndarray, task_dir: np.ndarray) -> dict:
    """Bias, aspect ratio and mean s.d. of final positions xf (trials, 2) (Fig. 2 caption).

    bias: mean absolute task error |task_dir · xf| (distance from the zero-error line; Sim 2
    replaces it by the mean distance between the masses, see :func:`run_final_point`);
    aspect ratio: s.d. along the task-irrelevant direction over s.d. along the task-relevant
    one, and ``log_aspect_ratio_se`` the s.e. of its logarithm over trials
    (:func:`~.criteria.log_sd_ratio`); mean_sd: the average of the two s.d.
    """
    relevant = xf @ task_dir
    irrelevant = xf @ np.array([-task_dir[1], task_dir[0]])
    sd_rel, sd_irr = relevant.std(ddof=1), irrelevant.std(ddof=1)
    return {"bias": float(np.mean(np.abs(relevant))), "aspect_ratio": float(sd_irr / sd_rel),
            "mean_sd": float((sd_rel + sd_irr) / 2), "sd_relevant": float(sd_rel),
            "sd_irrelevant": float(sd_irr), "log_aspect_ratio_se": log_sd_ratio(irrelevant, relevant)[1]}


# --- build → solve → simulate → measure ----------------------------------------------------
def run_final_point(kind: str, trials: int, rng: np.random.Generator, **params):
    """Sim 1 or 2 (``params``: those of :func:`final_point_task`): returns (policy, trials,
    plant, task direction, final positions (trials, 2), :func:`final_state_stats`)."""
    problem, plant, direction = final_point_task(kind, **params)
    policy = solve_finite_horizon(problem.A, problem.B, problem.H, problem.Q, problem.R, problem.x1,
                                  problem.S1, C=problem.C, sensor_cov=problem.sensor_cov)
    trials_ = simulate(policy, trials, rng)
    xf = trials_.x[:, -1, plant.index["pos"]]
    stats = final_state_stats(xf, direction)
    if kind == "intercept":  # bias as a distance between the masses (Fig. 2 caption)
        stats["bias"] = float(np.mean(np.abs(xf[:, 0] - xf[:, 1])))
    return policy, trials_, plant, direction, xf, stats


# --- reproductions -------------------------------------------------------------------------
@reproduction("todorov2002-fig1", title="Redundancy exploitation in a one-step task (Fig. 1)",
              source="Todorov & Jordan 2002, Fig. 1 and main text", trials=FIG1["n"])
def fig1(ctx):
    """Optimal law u1 = u2 = -Err/2 versus the desired-state law u_i = X*/2 - a x_i.

    x_final = a x + u (1 + σ ε), X* = 2, a = σ = 0.8, x ~ N((1, 1), I). Aspect ratio: s.d. of
    the final state along the redundant direction (1, -1)/√2 over s.d. along (1, 1)/√2.
    """
    p = FIG1
    rng = ctx.rng()
    x = np.asarray(p["mean"]) + rng.standard_normal((ctx.trials, 2))
    eps = rng.standard_normal((ctx.trials, 2))
    err = p["a"] * x.sum(1) - p["X_star"]
    laws = {"optimal": np.repeat(-err[:, None] / 2, 2, axis=1),
            "desired": p["X_star"] / 2 - p["a"] * x}
    metrics, finals, comp = {}, {}, {}
    for name, u in laws.items():
        xf = p["a"] * x + u * (1 + p["sigma"] * eps)
        finals[name] = xf
        red = (xf[:, 0] - xf[:, 1]) / np.sqrt(2)
        rel = (xf[:, 0] + xf[:, 1]) / np.sqrt(2)
        comp[name] = (red, rel, xf.sum(1) - p["X_star"], np.abs(u).mean(1))
        metrics[f"{name}_aspect_ratio"] = float(red.std(ddof=1) / rel.std(ddof=1))
        metrics[f"{name}_task_error_var"] = float(np.var(xf.sum(1) - p["X_star"], ddof=1))
        metrics[f"{name}_mean_abs_u"] = float(np.mean(np.abs(u)))
        metrics[f"{name}_log_aspect_ratio_se"] = log_sd_ratio(red, rel)[1]
    ctx.save_figure(plot_fig1(finals, p, metrics), "fig1")
    # the two laws act on the same initial states and noise: their differences are paired
    lo, se_lo = log_sd_ratio(*comp["optimal"][:2])
    ld, se_ld = log_sd_ratio(*comp["desired"][:2])
    d_err, se_err = var_difference(comp["desired"][2], comp["optimal"][2])
    du = comp["desired"][3] - comp["optimal"][3]
    d_u, se_u = float(du.mean()), se_of_mean(du)
    metrics.update(task_error_var_difference_se=se_err, mean_abs_u_difference_se=se_u)
    crit = f"exceeds 0 by more than {Z:g} standard errors over the {ctx.trials} trials (delta method"
    claims = [
        paper("optimal law: the final distribution is elongated in the redundant direction (aspect ratio > 1)",
              exceeds(lo, se_lo),
              f"aspect ratio {metrics['optimal_aspect_ratio']:.3f}: log {lo:.3f} = {lo / se_lo:.0f} s.e.",
              quote="Applying the optimal control law to the (otherwise symmetric) stochastic system produces "
                    "a variability pattern elongated in the redundant dimension (Fig. 1, left).",
              where="Fig. 1; main text", criterion=f"log aspect ratio {crit})"),
        check("desired-state law: the final distribution is symmetric (aspect ratio 1 within "
              f"{Z:g} s.e.; by construction: under u_i = X*/2 − a x_i the two coordinates are i.i.d.)",
              abs(ld) < Z * se_ld,
              f"aspect ratio {metrics['desired_aspect_ratio']:.3f}: log {ld:+.4f} = {ld / se_ld:+.1f} s.e."),
        paper("optimal law has the smaller task error", exceeds(d_err, se_err),
              f"task-error variance {metrics['optimal_task_error_var']:.3f} < {metrics['desired_task_error_var']:.3f} "
              f"(difference {d_err / se_err:.0f} s.e.)",
              quote="Comparing the two covariance ellipses (Fig. 1, middle) reveals that the optimal control law "
                    "achieved low task error by allowing variability in the redundant dimension.",
              where="Fig. 1; main text", criterion=f"the task-error variance difference {crit}, the laws paired)"),
        paper("optimal law uses smaller controls", exceeds(d_u, se_u),
              f"mean |u| {metrics['optimal_mean_abs_u']:.3f} < {metrics['desired_mean_abs_u']:.3f} "
              f"(difference {d_u / se_u:.0f} s.e.)",
              quote="Second, the optimal control signals are smaller than the control signals needed to "
                    "instantiate the best possible desired state (Fig. 1).",
              where="Fig. 1; main text", criterion=f"the mean |u| difference {crit}, the laws paired)"),
    ]
    return metrics, claims


def _final_point_reproduction(ctx, kind: str, title: str):
    policy, trials_, plant, direction, xf, stats = run_final_point(kind, ctx.trials, ctx.rng())
    metrics = {k: stats[k] for k in ("aspect_ratio", "bias", "mean_sd", "sd_relevant", "sd_irrelevant")}
    metrics["expected_cost"] = policy.expected_cost
    metrics["mc_cost"] = float(trials_.cost.mean())
    metrics["iterations"] = policy.iterations
    fig = plot_final_point(trials_.x, policy.x_mean, plant.index["pos"], DT, xf, direction,
                           f"final states ({ctx.trials} trials): aspect ratio {stats['aspect_ratio']:.2f}",
                           title)
    ctx.save_figure(fig, kind)
    metrics["log_aspect_ratio_se"] = stats["log_aspect_ratio_se"]
    lar, se = np.log(stats["aspect_ratio"]), stats["log_aspect_ratio_se"]
    claims = [paper("final-state distribution elongated orthogonal to the task-error direction "
                    "(aspect ratio > 1)", exceeds(lar, se),
                    f"aspect ratio {stats['aspect_ratio']:.3f}: log {lar:.3f} = {lar / se:.0f} s.e.",
                    quote=QUOTES[kind], where=f"Fig. 2a; Suppl. Notes §3 (Sim {1 if kind == 'aiming' else 2})",
                    criterion=f"log aspect ratio exceeds 0 by more than {Z:g} standard errors over the "
                              f"{ctx.trials} trials (delta method)")]
    return metrics, claims


QUOTES = {"aiming": "On different trials, the optimally controlled movement ended in different locations that "
                    "were clustered along the line of sight-orthogonal to the task-error dimension (Fig. 2a, Aiming).",
          "intercept": "The state covariance ellipsoid is again orthogonal to the (now different) taskerror "
                       "dimension (Fig. 2a, Intercept)."}


@reproduction("todorov2002-sim1", title="Aiming: end on the line of sight (Sim 1, Fig. 2a)",
              source="Todorov & Jordan 2002, Sim 1; Suppl. §3", trials=1000)
def sim1(ctx):
    return _final_point_reproduction(ctx, "aiming", "Sim 1 (aiming): end anywhere on $X_2 = X_1\\tan(-20°)$")


@reproduction("todorov2002-sim2", title="Intercept: two masses end together (Sim 2, Fig. 2a)",
              source="Todorov & Jordan 2002, Sim 2; Suppl. §3", trials=1000)
def sim2(ctx):
    return _final_point_reproduction(ctx, "intercept", "Sim 2 (intercept): two 1-D masses end at $X_1 = X_2$")
