"""Todorov & Jordan 2002, Sims 5–6 (Fig. 4): throwing, task-optimal versus tracking control.

Sim 5: from (1, 0.3) m ± 4 cm, pass the release region (0.7, 0) m at 750 ms with the ball
(position + 0.5 s × velocity at release) landing on (2.2, 0) m; stop at 900 ms anywhere.
Sim 6: a controller that tracks Sim 5's mean path. The plant and time convention:
:mod:`.trajectory`.

Choices where the paper gives a figure but not its numbers (the constants below):

* Sim 6 tracking targets: Sim 5's mean positions at 10 times equally spaced over the movement,
  90, 180, …, 900 ms (the last is the end), weight 1/(P + 2) = 1/12 as printed, no stopping.
* "The trajectory-tracking controller managed to bring positional variance to almost zero at
  the end of the movement" is a statement about the variance itself, so it is judged on one
  common scale: the tracking controller's end variance against the optimal controller's peak
  in the same window (Fig. 4b normalizes "peak variance" to 1 without saying per curve) and
  against its own variance at the start of the movement. The paper prints no number for
  "almost zero"; it is read as below 5 % (a twentieth of Fig. 4b's unit axis) of both. The
  per-curve ratio (end over the tracking curve's own peak in the window) is reported beside
  it, and :func:`tracking_weight_sweep` reports both at 0.1–10 × the printed weight.
* Fig. 4b on the model: a 500-ms window, 400–900 ms (the paper's "500-ms time window" around
  peak velocity; peak velocity is near release at 750 ms and the movement ends at 900 ms);
  variance = det of the 2×2 position covariance (exact moments), normalized to its peak in the
  window; correlation of the end-point coordinates with x(t), y(t), averaged over x and y
  (exact lagged covariances, checked against the Monte Carlo trials).
* The other criteria: variance "accumulates after release" when end/release > 1 (the value the
  data's 7.6 ± 2.2 was tested against); r ≈ 0.5 at the paper's printed precision (0.45–0.55);
  "near 0" as nearer 0 than the optimal controller's 0.5 (|r| < 0.25). All are exact moments.
"""

from __future__ import annotations

import numpy as np

from ....controllers.costs import CostBuilder, position_error, stop_error
from ....controllers.linear_sim import moments, simulate
from .. import paper, reproduction
from .criteria import rounds_to
from .figures import plot_sim5_6
from .trajectory import ms_of, point_mass, point_mass_problem, solve, step_of

# --- parameters (Suppl. §3; choices in the module docstring) -------------------------------
HAND_START = (1.0, 0.3)                                      # m, mean
HAND_START_SD = 0.04                                         # m, circular Gaussian
RELEASE_MS, STOP_MS = 750, 900
RELEASE_AT = (0.7, 0.0)                                      # m, release region
FLIGHT_S = 0.5                                               # s at constant velocity
BALL_TARGET = (2.2, 0.0)                                     # m
TRACK_POINTS = 10
# Sim 6 sensitivity (reported, not a claim): the tracking weight times these factors
TRACK_WEIGHT_SCALES = (0.1, 0.3, 1.0, 3.0, 10.0)
# the sweep's solver tolerance: at 10 × the weight the iteration's relative cost change stops
# falling near 1e-11 (roundoff) and never meets 1e-12 together with the gains; 1e-10 is met at
# every scale in ≤ 11 iterations, and further iterations only wander (the end/peak ratio by
# ~1e-6 over 5,000), so the sweep's numbers are good to about 1e-6
SWEEP_RTOL = 1e-10
FIG4_WINDOW_MS = (400, 900)
DATA_END_RELEASE_RATIO = 7.6                                 # experiment 4 (main text)
NEAR_ZERO = 0.05     # "almost zero": below 5 % of the common-scale peak (a twentieth of Fig. 4b's axis)


# --- build ---------------------------------------------------------------------------------
def throw_task():
    """Sim 5: from (1, 0.3) m ± 4 cm, pass the release region (0.7, 0) m at 750 ms with the ball
    (position + 0.5 s × velocity at release) landing on (2.2, 0) m; stop at 900 ms anywhere.
    Returns (problem, plant, ball error rows (2, plant.n))."""
    plant = point_mass()
    n, P, V, c = plant.n, plant.index["pos"], plant.index["vel"], plant.index["extra"][0]
    N, k = step_of(STOP_MS) + 1, step_of(RELEASE_MS)
    ball = position_error(n, P, const=c, value=BALL_TARGET)
    ball[:, V] += FLIGHT_S * np.eye(2)
    w = 1.0 / (2 + 2)  # P = 2 positional constraints (release region, ball) + stopping
    Q = (CostBuilder(n, N).add(k, position_error(n, P, const=c, value=RELEASE_AT), w).add(k, ball, w)
         .add(-1, stop_error(n, V, plant.index["force"]), w).Q)
    return point_mass_problem(plant, Q, HAND_START, start_sd=HAND_START_SD), plant, ball


def tracking_task(mean_pos, plant, weight_scale=1.0):
    """Sim 6: track ``mean_pos`` (N, 2) at 10 times equally spaced over the movement (the last
    at the end), constant-1-state targets, no stopping term; weight 1/(P + 2) as printed, times
    ``weight_scale`` (1 in the reproduction; other values for the sensitivity sweep)."""
    N = mean_pos.shape[0]
    times = [int(round(j * N / TRACK_POINTS)) - 1 for j in range(1, TRACK_POINTS + 1)]
    w = weight_scale / (TRACK_POINTS + 2)
    Q = CostBuilder(plant.n, N).track(plant.index["pos"], mean_pos[times], plant.index["extra"][0], times, w).Q
    return point_mass_problem(plant, Q, HAND_START, start_sd=HAND_START_SD), times


# --- measure -------------------------------------------------------------------------------
def end_cross_cov(policy, mom=None) -> np.ndarray:
    """Cov(z[N-1], z[t]) for every t, z = [x; xhat] (exact): (N, 2n, 2n).

    With u = -L xhat the pair evolves as z' = F z + noise, F = [[A, -BL], [KH, A - BL - KH]]
    (the policy's own model as the plant), and the noise after t has zero mean given z[t]
    (control-dependent noise included), so Cov(z[s], z[t]) = F[s-1]…F[t] Cov(z[t]).
    """
    mom = moments(policy) if mom is None else mom
    pr = policy.problem
    A, B, H = pr.A, pr.B, pr.H
    out = np.empty_like(mom.cov)
    Phi = np.eye(mom.cov.shape[1])
    for t in range(policy.N - 1, -1, -1):
        out[t] = Phi @ mom.cov[t]
        if t:
            L, K = policy.L[t - 1], policy.K[t - 1]
            Phi = Phi @ np.block([[A, -B @ L], [K @ H, A - B @ L - K @ H]])
    return out


def throw_stats(policy, plant, ball):
    """Fig. 4b quantities from the exact moments: det of the position covariance, correlation
    of the end-point with the position at each time (mean over x, y), ball error (m)."""
    mom = moments(policy)
    P, V = plant.index["pos"], plant.index["vel"]
    cov = mom.x_cov
    det = np.array([np.linalg.det(c[np.ix_(P, P)]) for c in cov])
    cc = end_cross_cov(policy, mom)
    corr = np.array([np.mean([cc[t][i, i] / np.sqrt(cov[-1][i, i] * cov[t][i, i]) for i in P])
                     for t in range(policy.N)])
    k, n = step_of(RELEASE_MS), plant.n
    err = ball @ mom.x_mean[k][:n]             # the constant state is 1: E x is the ball error
    spread = float(np.trace(ball @ cov[k][:n, :n] @ ball.T))
    return dict(det=det, corr=corr, ball_rms=float(np.sqrt(err @ err + spread)),
                ball_bias=float(np.linalg.norm(err)), ball_sd=float(np.sqrt(spread)),
                mean_pos=policy.x_mean[:, P], speed=np.linalg.norm(policy.x_mean[:, V], axis=1))


def _reversal_ms(vx):
    """Time (ms) of the first backward-to-forward reversal of the mean x velocity (NaN if none)."""
    k = np.flatnonzero((vx[:-1] < 0) & (vx[1:] >= 0))
    return float(ms_of(int(k[0]) + 1)) if len(k) else float("nan")


def _window(det):
    return det[step_of(FIG4_WINDOW_MS[0]):step_of(FIG4_WINDOW_MS[1]) + 1]


def fig4_numbers(st, suffix: str) -> dict:
    k, e = step_of(RELEASE_MS), step_of(STOP_MS)
    w0 = step_of(FIG4_WINDOW_MS[0])
    win = _window(st["det"])
    return {
        f"end_release_var_ratio_{suffix}": float(st["det"][e] / st["det"][k]),
        f"end_var_over_peak_{suffix}": float(st["det"][e] / win.max()),
        f"peak_var_time_ms_{suffix}": float(ms_of(w0 + int(np.argmax(win)))),
        f"release_end_corr_{suffix}": float(st["corr"][k]),
        f"ball_error_{suffix}": st["ball_rms"],
        f"ball_bias_{suffix}": st["ball_bias"],
        f"ball_sd_{suffix}": st["ball_sd"],
        f"end_speed_{suffix}": float(st["speed"][-1]),
    }


def tracking_weight_sweep(opt, plant, ball, scales=TRACK_WEIGHT_SCALES) -> dict:
    """How Fig. 4b's tracking end variance depends on the tracking weight (the paper prints one,
    1/(P + 2)): end variance over its own peak in the window, over the optimal controller's peak
    in the window (the common scale), and the ball error (m, rms) for each ``scales[i]`` × the
    printed weight. The printed weight is the scale 1."""
    mean_pos = opt.x_mean[:, plant.index["pos"]]
    peak_opt = _window(throw_stats(opt, plant, ball)["det"]).max()
    ratio, common, ball_rms = [], [], []
    for s in scales:
        st = throw_stats(solve(tracking_task(mean_pos, plant, s)[0], rtol=SWEEP_RTOL), plant, ball)
        ratio.append(float(st["det"][-1] / _window(st["det"]).max()))
        common.append(float(st["det"][-1] / peak_opt))
        ball_rms.append(st["ball_rms"])
    return {"tracking_weight_scales": [float(s) for s in scales],
            "end_var_over_peak_tracking_vs_weight": ratio,
            "end_var_tracking_over_peak_optimal_vs_weight": common,
            "ball_error_tracking_vs_weight": ball_rms}


# --- build → solve → measure ---------------------------------------------------------------
def sim5_6_model():
    """Solve Sim 5 and Sim 6; return (metrics, policies, stats, plant)."""
    problem, plant, ball = throw_task()
    opt = solve(problem)
    track_problem, track_times = tracking_task(opt.x_mean[:, plant.index["pos"]], plant)
    track = solve(track_problem)
    pols = {"optimal": opt, "tracking": track}
    st = {name: throw_stats(p, plant, ball) for name, p in pols.items()}
    metrics = {}
    for name in st:
        metrics.update(fig4_numbers(st[name], name))
    k, V = step_of(RELEASE_MS), plant.index["vel"]
    xm = st["optimal"]["mean_pos"]
    metrics.update({
        "data_end_release_var_ratio": DATA_END_RELEASE_RATIO,
        "release_pos_mean_optimal": xm[k], "release_vel_mean_optimal": opt.x_mean[k, V],
        "backswing_min_x_optimal": float(xm[:, 0].min()),
        "reversal_time_ms_optimal": float(ms_of(int(np.argmin(xm[:, 0])))),
        "tracking_target_times_ms": [float(v) for v in ms_of(track_times)],
        # Fig. 4b on one common scale (both curves over the optimal's peak in the window), and the
        # tracking controller's end variance over its own at the start of the movement
        "end_var_tracking_over_peak_optimal": float(st["tracking"]["det"][-1] / _window(st["optimal"]["det"]).max()),
        "end_var_over_start_tracking": float(st["tracking"]["det"][-1] / st["tracking"]["det"][0]),
        "reversal_time_from_velocity_ms_optimal": _reversal_ms(opt.x_mean[:, V[0]]),
    })
    metrics.update(tracking_weight_sweep(opt, plant, ball))
    return metrics, pols, st, plant


def sim5_6_claims(m) -> list:
    where = "Fig. 4b; main text; Suppl. Notes §3 (Sims 5–6)"
    exact = "exact moments (no sampling error)"
    common, own_start = m["end_var_tracking_over_peak_optimal"], m["end_var_over_start_tracking"]
    r_opt, r_trk = m["release_end_corr_optimal"], m["release_end_corr_tracking"]
    sweep = ", ".join(f"{c:.3f}" for c in m["end_var_tracking_over_peak_optimal_vs_weight"])
    return [
        paper("optimal: variance accumulates after release (end/release variance ratio > 1)",
              m["end_release_var_ratio_optimal"] > 1.0,
              f"ratio {m['end_release_var_ratio_optimal']:.2f} (data {DATA_END_RELEASE_RATIO} ± 2.2)",
              quote="The optimal controller is not concerned with where the movement ends; thus it allows spatial "
                    "variability to accumulate after release (Fig. 4b).", where=where,
              criterion=f"end/release variance ratio > 1, the value the data's ratio was tested against "
                        f"(7.6 ± 2.2, P < 0.05); {exact}"),
        paper("tracking brings the end variance to almost zero (on the common scale: below 5 % of the optimal "
              "controller's peak in the window and of its own start)",
              common < NEAR_ZERO and own_start < NEAR_ZERO,
              f"end variance {common:.3f} of the optimal's peak in the window, {own_start:.3f} of its own start; "
              f"per curve (its own peak in the window) {m['end_var_over_peak_tracking']:.2f}; common scale at "
              f"0.1–10 × the tracking weight: {sweep}",
              quote="In contrast, the trajectory-tracking controller managed to bring positional variance to "
                    "almost zero at the end of the movement.", where=where,
              criterion=f"end variance < {NEAR_ZERO:g} × the optimal controller's peak variance in the same "
                        f"400–900-ms window and < {NEAR_ZERO:g} × its own variance at the start (a twentieth "
                        f"of Fig. 4b's axis, on which peak variance is 1; the paper prints no number); {exact}"),
        paper("release–end correlation ≈ 0.5 for the optimal controller", rounds_to(r_opt, 0.5, 1),
              f"r = {r_opt:.3f} (Monte Carlo {m.get('release_end_corr_optimal_mc', float('nan')):.2f})",
              quote="the hand coordinates at impact/release were well correlated (r \\approx 0.5) with the "
                    "endpoint coordinates observed on the same trial.", where=where,
              criterion=f"r rounds to the paper's 0.5 at its printed precision (0.45 ≤ r < 0.55); {exact}"),
        paper("release–end correlation near 0 for the tracking controller", abs(r_trk) < 0.25,
              f"r = {r_trk:.3f}",
              quote="In contrast, the same correlation for the trajectorytracking controller was near 0.",
              where=where,
              criterion=f"|r| < 0.25: nearer the paper's 0 than its 0.5 for the optimal controller; {exact}"),
        paper("the optimal controller's ball error is smaller",
              m["ball_error_optimal"] < m["ball_error_tracking"],
              f"{m['ball_error_optimal'] * 100:.1f} < {m['ball_error_tracking'] * 100:.1f} cm rms, "
              f"{m['ball_error_tracking'] / m['ball_error_optimal']:.1f}× (s.d. about the mean "
              f"{m['ball_sd_optimal'] * 100:.1f} vs {m['ball_sd_tracking'] * 100:.1f})",
              quote="the optimal controller sends the ball to the target much more accurately because it takes "
                    "advantage of trajectory redundancy.", where="Fig. 4a; main text",
              criterion=f"rms ball error smaller (\"much\" is not quantified: the ratio is reported); {exact}"),
        paper("the backswing emerges: the optimal hand moves back past the release point and reverses "
              "before release (Fig. 4a)",
              m["backswing_min_x_optimal"] < RELEASE_AT[0] and m["reversal_time_from_velocity_ms_optimal"] < RELEASE_MS,
              f"mean path: min x {m['backswing_min_x_optimal']:.2f} m at {m['reversal_time_ms_optimal']:.0f} ms, "
              f"x velocity turns forward at {m['reversal_time_from_velocity_ms_optimal']:.0f} ms "
              f"(release at x = {RELEASE_AT[0]} m, {RELEASE_MS} ms)",
              quote="Note that the strategy of moving back and reversing was not built into the model—it emerged "
                    "from the operation of the optimal feedback controller.", where="Fig. 4a caption",
              criterion="the exact mean path's x falls below the release point's (0.7 m) and its x velocity "
                        "turns from backward to forward before release at 750 ms"),
    ]


@reproduction("todorov2002-sim5-6", title="Throwing: optimal control versus tracking its mean path (Sims 5–6, Fig. 4)",
              source="Todorov & Jordan 2002, Fig. 4, main text; Suppl. §3", trials=1000)
def sim5_6(ctx):
    metrics, pols, st, plant = sim5_6_model()
    # Monte Carlo trials: the Fig. 4a panels and a check of the exact correlation
    k, P = step_of(RELEASE_MS), plant.index["pos"]
    trials = {name: simulate(p, ctx.trials, ctx.rng(i)) for i, (name, p) in enumerate(pols.items())}
    for name, tr in trials.items():
        pos = tr.x[:, :, P]
        metrics[f"release_end_corr_{name}_mc"] = float(np.mean(
            [np.corrcoef(pos[:, k, i], pos[:, -1, i])[0, 1] for i in range(2)]))
    fig = plot_sim5_6({name: tr.x[:, :, P] for name, tr in trials.items()}, st, metrics,
                      release_ms=RELEASE_MS, window_ms=FIG4_WINDOW_MS, release_at=RELEASE_AT,
                      hand_start=HAND_START)
    ctx.save_figure(fig, "sim5_6")
    return metrics, sim5_6_claims(metrics)
