"""Todorov & Jordan 2002, Fig. 1, Sims 1–2 and Fig. 2b (mechanical redundancy).

Parameters (Suppl. §2–3): Δt = 10 ms; 1 kg point masses; second-order muscles τ1 = τ2 = 40 ms;
4 steps of extra sensory delay (50 ms in all); σs = σu = 0.4; r = 0.002, R = r/N·I; stopping
weights w_v = 0.1, w_f = 0.01; task-error scale 1/(P + 2) with P = 1 positional constraint.
Movements last 50 time steps (500 ms).
"""

from __future__ import annotations

import numpy as np

from ...controllers.costs import CostBuilder, position_error, stop_error
from ...controllers.delay import augment_delay
from ...controllers.linear_sim import simulate
from ...controllers.lqg import make_problem, solve_finite_horizon
from ...models.linear import tj_point_masses
from ..outputs.executor import run_map
from . import Claim, reproduction

# --- parameters (Todorov & Jordan 2002, Suppl. §2–3) ---------------------------------------
DT = 0.01               # s
N_STEPS = 50            # time points (500 ms)
SIGMA_U = 0.4           # motor noise scale
SIGMA_S = 0.4           # sensory noise scale
DELAY_STEPS = 4         # extra delay: (4 + 1) × 10 ms = 50 ms
EFFORT_R = 0.002        # effort r; R = r / N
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
    one; mean_sd: the average of the two s.d.
    """
    relevant = xf @ task_dir
    irrelevant = xf @ np.array([-task_dir[1], task_dir[0]])
    sd_rel, sd_irr = relevant.std(ddof=1), irrelevant.std(ddof=1)
    return {"bias": float(np.mean(np.abs(relevant))), "aspect_ratio": float(sd_irr / sd_rel),
            "mean_sd": float((sd_rel + sd_irr) / 2), "sd_relevant": float(sd_rel),
            "sd_irrelevant": float(sd_irr)}


def run_final_point(kind: str, trials: int, rng: np.random.Generator, **params):
    problem, plant, direction = final_point_task(kind, **params)
    policy = solve_finite_horizon(problem.A, problem.B, problem.H, problem.Q, problem.R, problem.x1,
                                  problem.S1, C=problem.C, sensor_cov=problem.sensor_cov)
    trials_ = simulate(policy, trials, rng)
    xf = trials_.x[:, -1, plant.index["pos"]]
    stats = final_state_stats(xf, direction)
    if kind == "intercept":  # bias as a distance between the masses (Fig. 2 caption)
        stats["bias"] = float(np.mean(np.abs(xf[:, 0] - xf[:, 1])))
    return policy, trials_, plant, direction, xf, stats


# --- plot helpers --------------------------------------------------------------------------
def _ellipse(ax, mean, cov, nsd, **kw):
    w, V = np.linalg.eigh(cov)
    th = np.linspace(0, 2 * np.pi, 200)
    pts = mean[:, None] + V @ (nsd * np.sqrt(w)[:, None] * np.vstack([np.cos(th), np.sin(th)]))
    ax.plot(pts[0], pts[1], **kw)


def _final_scatter(ax, xf, direction, title, line=None):
    ax.plot(xf[:, 0] * 100, xf[:, 1] * 100, ".", ms=2, color="0.55", alpha=0.6)
    mean, cov = xf.mean(0), np.cov(xf.T)
    _ellipse(ax, mean * 100, cov * 1e4, 2.0, color="k", lw=2.5)
    span = 4 * np.sqrt(np.linalg.eigvalsh(cov).max()) * 100
    if line is not None:  # the zero-error line of the task
        d = np.array([-direction[1], direction[0]])
        pts = np.outer([-1, 1], d) * span * 1.5 + (line * 100)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:blue", lw=1, label="zero task error")
    te = np.outer([-1, 1], direction) * span + mean * 100
    ax.plot(te[:, 0], te[:, 1], "--", color="tab:red", lw=1.5, label="task-error direction")
    ax.set_aspect("equal")
    ax.set_xlabel("$X_1$ (cm)")
    ax.set_ylabel("$X_2$ (cm)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=7)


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
    metrics, finals = {}, {}
    for name, u in laws.items():
        xf = p["a"] * x + u * (1 + p["sigma"] * eps)
        finals[name] = xf
        red = (xf[:, 0] - xf[:, 1]) / np.sqrt(2)
        rel = (xf[:, 0] + xf[:, 1]) / np.sqrt(2)
        metrics[f"{name}_aspect_ratio"] = float(red.std(ddof=1) / rel.std(ddof=1))
        metrics[f"{name}_task_error_var"] = float(np.var(xf.sum(1) - p["X_star"], ddof=1))
        metrics[f"{name}_mean_abs_u"] = float(np.mean(np.abs(u)))

    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.4), sharex=True, sharey=True)
    probe = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])
    for ax, (name, xf) in zip(axes, finals.items()):
        ax.plot(xf[:2000, 0], xf[:2000, 1], ".", ms=1.5, color="0.7")
        _ellipse(ax, np.asarray(p["mean"]), np.eye(2), 1, color="0.4", lw=1, ls=":", label="initial (1 s.d.)")
        _ellipse(ax, xf.mean(0), np.cov(xf.T), 1, color="k", lw=2.5, label="final (1 s.d.)")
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
    fig.suptitle("Fig. 1: the optimal law lets variability grow in the redundant direction")
    ctx.save_figure(fig, "fig1")
    claims = [
        Claim("optimal final distribution is elongated in the redundant direction (aspect ratio > 1)",
              metrics["optimal_aspect_ratio"] > 1.2 and abs(metrics["desired_aspect_ratio"] - 1) < 0.1,
              f"optimal {metrics['optimal_aspect_ratio']:.3f}, desired {metrics['desired_aspect_ratio']:.3f}"),
        Claim("optimal law has the smaller task error",
              metrics["optimal_task_error_var"] < metrics["desired_task_error_var"],
              f"{metrics['optimal_task_error_var']:.3f} < {metrics['desired_task_error_var']:.3f}"),
        Claim("optimal law uses smaller controls",
              metrics["optimal_mean_abs_u"] < metrics["desired_mean_abs_u"],
              f"{metrics['optimal_mean_abs_u']:.3f} < {metrics['desired_mean_abs_u']:.3f}"),
    ]
    return metrics, claims


def _final_point_reproduction(ctx, kind: str, title: str):
    policy, trials_, plant, direction, xf, stats = run_final_point(kind, ctx.trials, ctx.rng())
    metrics = {k: stats[k] for k in ("aspect_ratio", "bias", "mean_sd", "sd_relevant", "sd_irrelevant")}
    metrics["expected_cost"] = policy.expected_cost
    metrics["mc_cost"] = float(trials_.cost.mean())
    metrics["iterations"] = policy.iterations

    import matplotlib.pyplot as plt
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.4))
    t = np.arange(policy.N) * DT * 1000
    P = plant.index["pos"]
    for i, c in zip(P, ("tab:blue", "tab:orange")):
        ax0.plot(t, trials_.x[:30, :, i].T * 100, color=c, lw=0.5, alpha=0.5)
        ax0.plot(t, policy.x_mean[:, i] * 100, color=c, lw=2.5, label=f"$X_{i + 1}$ mean")
    ax0.set_xlabel("time (ms)"), ax0.set_ylabel("position (cm)"), ax0.legend(fontsize=8)
    ax0.set_title("30 trials and the mean path")
    _final_scatter(ax1, xf, direction, f"final states ({ctx.trials} trials): aspect ratio "
                   f"{stats['aspect_ratio']:.2f}", line=np.zeros(2))
    fig.suptitle(title)
    ctx.save_figure(fig, kind)
    claims = [Claim("final-state distribution elongated orthogonal to the task-error direction "
                    "(aspect ratio > 1)", stats["aspect_ratio"] > 1.0, f"aspect ratio {stats['aspect_ratio']:.3f}")]
    return metrics, claims


@reproduction("todorov2002-sim1", title="Aiming: end on the line of sight (Sim 1, Fig. 2a)",
              source="Todorov & Jordan 2002, Sim 1; Suppl. §3", trials=1000)
def sim1(ctx):
    return _final_point_reproduction(ctx, "aiming", "Sim 1 (aiming): end anywhere on $X_2 = X_1\\tan(-20°)$")


@reproduction("todorov2002-sim2", title="Intercept: two masses end together (Sim 2, Fig. 2a)",
              source="Todorov & Jordan 2002, Sim 2; Suppl. §3", trials=1000)
def sim2(ctx):
    return _final_point_reproduction(ctx, "intercept", "Sim 2 (intercept): two 1-D masses end at $X_1 = X_2$")


# Fig. 2b sweep: each parameter varied linearly, one at a time (Fig. 2 caption).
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


def _trend(values, ys) -> float:
    """Spearman rank correlation of ys with the swept values (+1: rises, -1: falls)."""
    from scipy.stats import spearmanr
    return float(spearmanr(values, ys).statistic)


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
            trends[(q, name)] = _trend(vals, metrics[f"{q}_vs_{name}"])
    metrics["trend_spearman"] = {f"{q}_vs_{name}": v for (q, name), v in trends.items()}

    import matplotlib.pyplot as plt
    labels = {"motor_noise": "motor noise $\\sigma_u$", "sensory_noise": "sensory noise $\\sigma_s$",
              "delay_ms": "sensory delay (ms)", "effort": "effort penalty r",
              "movement_time_ms": "movement time (ms)"}
    fig, axes = plt.subplots(3, 5, figsize=(15, 8), sharey="row")
    for j, name in enumerate(SWEEP):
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
    fig.suptitle(f"Fig. 2b: intercept task, one parameter at a time ({ctx.trials} trials per setting)")
    ctx.save_figure(fig, "fig2b")

    # Spearman > 0.8 over 7–8 settings: a monotone trend that sampling noise at 5,000 trials
    # (about 1 % relative s.e. on each s.d.) cannot produce by chance.
    def rises(q, name):
        return trends[(q, name)] > 0.8

    def falls(q, name):
        return trends[(q, name)] < -0.8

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
