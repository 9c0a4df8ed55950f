"""Todorov & Jordan 2002, Sims 3–6 (Figs. 3–4, trajectory redundancy): the paper's claims as numbers.

The reproductions run on the library's plant as is (second-order muscle as two printed
first-order filters in series, :func:`mjofc.models.linear.tj_point_masses`). Every claim record
is checked (:func:`reproduction_run.check_claim_records`: kind, verbatim quote, criterion, a
departure inside its recorded range), and the numbers behind the claims are tested against
closed forms, independent runs or their sampling error.
"""


import numpy as np
import pytest

from mjofc.controllers.linear_sim import simulate
from mjofc.tasks.analysis.trajectory import PathVariance, modulation_index, path_variance, resample_along_path
from mjofc.tasks.reproductions.todorov2002 import throwing, via_points
from mjofc.tasks.reproductions.todorov2002.trajectory import solve

from reproduction_run import check_claim_records, run_checked


def run(name, tmp_path, trials=None, seed=0):
    res = run_checked(name, tmp_path / name, trials=trials, seed=seed, figures_required=False)
    check_claim_records(res.claims)
    return res


# --- the along-path analysis ---------------------------------------------------------------
def test_path_variance_of_known_scatter():
    """Straight 10-cm paths, each offset sideways by N(0, 0.5²) cm and sampled unevenly in time:
    the variance along the path is the sideways variance, 0.25 cm², at every point."""
    rng = np.random.default_rng(0)
    trials, T = 4000, 60
    t = np.sort(rng.uniform(0, 1, (trials, T)), axis=1)
    t[:, 0], t[:, -1] = 0, 1
    paths = np.stack([10 * t, np.zeros_like(t) + 0.5 * rng.standard_normal((trials, 1))], axis=2)
    pv = path_variance(paths)
    # 4,000 trials: the relative s.e. of a variance is sqrt(2/4000) = 2.2 %; 8 % is > 3 s.e.
    assert pv.var[pv.keep] == pytest.approx(0.25, rel=0.08)
    assert pv.mean[:, 0] == pytest.approx(np.linspace(0, 10, 100), abs=1e-9)
    # 5 % trimmed at each end of 100 points (fractions i/99): points 5..94 are kept
    assert pv.keep.sum() == 90 and not pv.keep[4] and pv.keep[5] and not pv.keep[95]
    # resampling is by arc length, not time: the uneven time samples do not show
    res = resample_along_path(paths, 100)
    assert np.allclose(res[:, :, 0], np.linspace(0, 10, 100))


def test_nearest_point_quantization_is_removed_by_the_polyline_form():
    """Paths of different lengths: their 100 points are not aligned, so the nearest *point*
    is off by up to half a spacing along the path (variance spacing²/12); the nearest point on
    the polyline is not."""
    rng = np.random.default_rng(1)
    L = 10 * (1 + 0.05 * rng.uniform(-1, 1, 2000))           # 9.5..10.5 cm paths
    s = np.linspace(0, 1, 200)[None] * L[:, None]
    paths = np.stack([s, np.zeros_like(s)], axis=2)
    exact = path_variance(paths, on="polyline")
    points = path_variance(paths, on="points")
    assert np.max(exact.var[exact.keep]) < 1e-20
    spacing = 10 / 99
    assert np.mean(points.var[points.keep]) == pytest.approx(spacing ** 2 / 12, rel=0.5)


def test_modulation_index_is_range_over_mean_in_the_middle_60_percent():
    s = np.linspace(0, 1, 101)
    var = 1 + 0.5 * np.sin(2 * np.pi * 3 * s) + 10 * (s < 0.1)  # the spike lies outside
    pv = PathVariance(s=s, var=var, mean=np.zeros((101, 2)), keep=np.ones(101, bool))
    mid = (s >= 0.2) & (s <= 0.8)
    assert modulation_index(pv) == pytest.approx((var[mid].max() - var[mid].min()) / var[mid].mean())
    assert modulation_index(pv) == pytest.approx(1.0, abs=0.02)


# --- Sim 3 ---------------------------------------------------------------------------------
def test_passage_time_search_finds_the_brute_force_optimum():
    """One via point in a 300-ms movement: the compass search returns the best of all times."""
    N, start, targets = 30, (0.0, 0.0), np.array([[0.05, 0.05], [0.10, 0.0]])
    costs = {k: via_points._via_cost((start, targets, (k, N - 1), N)) for k in range(1, N - 1)}
    best = min(costs, key=costs.get)
    steps, cost, n_eval = via_points.optimize_passage_times(start, targets, N, (5,), processes=1)
    assert steps == (best,) and cost == pytest.approx(costs[best], rel=1e-9)
    assert n_eval < N - 2  # fewer evaluations than the brute force


def test_sim3_via_points(tmp_path):
    res = run("todorov2002-sim3", tmp_path, trials=400)
    m = res.metrics
    # The optimized passage times come from the exact expected cost (no sampling noise): 440,
    # 760, 1090 ms against the paper's 460, 750, 1050 (data 400, 720, 1040). The first and last
    # segments, which start from and end at rest, take longer than the middle ones, as in the
    # paper (460, 290, 300, 470 ms for the four segments).
    assert max(abs(d) for d in m["passage_time_diff_ms"]) <= 40
    seg = np.diff([0] + m["passage_times_ms"] + [via_points.SIM3_DURATION_MS])
    assert min(seg[0], seg[3]) > max(seg[1], seg[2])
    assert m["expected_cost_at_paper_times_rel"] > 0  # the optimum beats the paper's times
    assert max(m["via_point_miss_cm_A"]) < 0.5        # the mean path passes the targets
    assert len(m["passage_times_B_ms"]) == 20 and m["passage_times_B_ms"][-1] == via_points.SIM3_DURATION_MS
    # 400 trials: the relative s.e. of one along-path variance is about sqrt(2/400) = 7 %, and
    # A and B share their noise draws (common random numbers), so their ratios vary less: over
    # 8 seeds of 300 trials the ratios below ranged 0.20–0.24 (at/between in A), 0.35–0.48
    # (modulation B/A), 1.29–1.40 (B/A at A's targets) and 0.39–0.43 (B/A between); at 1,000
    # trials 0.23, 0.38, 1.32, 0.41 (seed 0). The bounds leave > 3 s.e. of room.
    vA, bA = m["var_at_targets_A"], m["var_between_targets_A"]              # 0.16 vs 0.67 cm²
    vB, bB = m["var_at_targets_B"], m["var_between_targets_B"]              # 0.21 vs 0.28 cm²
    assert vA < 0.4 * bA                                                    # data 0.14 vs 0.26
    assert m["modulation_index_B"] < 0.7 * m["modulation_index_A"]          # 0.52 vs 1.40
    assert vB > 1.15 * vA                                                   # data 0.18 vs 0.14
    assert bB < 0.6 * bA                                                    # data 0.18 vs 0.26
    assert all(m[k] > 0 for k in ("var_between_minus_at_A_se", "modulation_index_A_minus_B_se",
                                  "var_at_targets_B_minus_A_se", "var_between_targets_A_minus_B_se"))
    assert res.all_held, [c for c in res.claims if not c.ok]


# --- Sim 4 ---------------------------------------------------------------------------------
def test_sim4_small_target(tmp_path):
    res = run("todorov2002-sim4", tmp_path, trials=400)
    m = res.metrics
    # small 0.07 vs large 0.11 cm² (data 0.34 vs 0.42): small/large ranged 0.59–0.64 over 8
    # seeds of 300 and 1,000 trials; 0.75 is > 3 s.e. of a 400-trial ratio away
    assert m["var_small_target"] < 0.75 * m["var_large_target"]
    assert all(s < l for s, l in zip(m["var_small_target_by_condition"], m["var_large_target_by_condition"]))
    # the same ordering in the exact (noise-free) variance at the passage times (0.13 vs 0.23)
    assert m["var_small_target_exact"] < 0.75 * m["var_large_target_exact"]
    # more variance at the remaining target than when both are large: an 8 % gap (0.113 vs
    # 0.106 cm² at 1,000 trials), but the three conditions share their noise draws (common
    # random numbers), so the ratio is stable: 1.06–1.10 over 8 seeds of 300 trials,
    # 1.07–1.08 over 8 seeds of 1,000
    assert m["var_large_target"] > 1.02 * m["var_large_targets_when_equal"]
    assert res.all_held, [c for c in res.claims if not c.ok]


# --- Sims 5–6 ------------------------------------------------------------------------------
def test_sim5_6_throwing(tmp_path):
    res = run("todorov2002-sim5-6", tmp_path)  # 1,000 trials (the Monte Carlo check only)
    m = res.metrics
    # Variances, correlations and ball errors are exact (moment propagation): no sampling noise.
    # The Monte Carlo correlation agrees: s.e. of r ≈ (1 - r²)/sqrt(1000) ≈ 0.03 per axis.
    for name in ("optimal", "tracking"):
        assert m[f"release_end_corr_{name}_mc"] == pytest.approx(m[f"release_end_corr_{name}"], abs=0.08)
    assert m["end_release_var_ratio_optimal"] > 2          # 5.3 (data 7.6): variance grows after release
    assert 0.3 <= m["release_end_corr_optimal"] <= 0.7     # 0.49 (paper ≈ 0.5)
    assert abs(m["release_end_corr_tracking"]) < 0.2       # -0.08 (paper ≈ 0)
    assert m["ball_error_optimal"] < 0.5 * m["ball_error_tracking"]  # 3.8 vs 28.9 cm rms
    assert m["ball_sd_optimal"] < m["ball_sd_tracking"]              # not only the bias (3.7 vs 9.7)
    assert m["backswing_min_x_optimal"] < 0.6 and m["reversal_time_ms_optimal"] < throwing.RELEASE_MS
    assert m["end_speed_optimal"] < 0.5                    # 0.21 m/s: the hand (nearly) stops
    # Fig. 4b's "almost zero" on the common scale. Exact moments, so these are regression checks
    # against independent runs of this model (1.5 % of the optimal controller's peak in the
    # window; 16 % of the tracking curve's own peak, reported beside the claim): the tracking
    # end variance is also under 1 % of its own start (the 4-cm initial spread).
    assert m["end_var_tracking_over_peak_optimal"] == pytest.approx(0.015, rel=0.1)
    assert m["end_var_over_peak_tracking"] == pytest.approx(0.16, rel=0.1)
    assert m["end_var_over_start_tracking"] < 0.01
    # The sweep (exact, no sampling noise): weaker tracking lowers the per-curve ratio (0.037 at
    # x0.1) but sends the ball further off (43 cm rms against 29 at the printed weight);
    # stronger tracking does the reverse (0.32 / 0.42, 23 / 18 cm). On the common scale the end
    # variance stays near zero at every weight (0.6–2 % of the optimal's peak).
    sc, r, e, common = (np.asarray(m[k]) for k in ("tracking_weight_scales", "end_var_over_peak_tracking_vs_weight",
                                              "ball_error_tracking_vs_weight",
                                              "end_var_tracking_over_peak_optimal_vs_weight"))
    assert r[sc == 1.0][0] == pytest.approx(m["end_var_over_peak_tracking"], rel=1e-9)
    assert common[sc == 1.0][0] == pytest.approx(m["end_var_tracking_over_peak_optimal"], rel=1e-9)
    assert (r[sc < 1] < 0.1).all() and (np.diff(r) > 0).all() and (np.diff(e) < 0).all()
    assert (common < 0.05).all()
    assert all(c.kind == "paper" for c in res.claims)
    assert res.all_held, [c for c in res.claims if not c.ok]


def test_exact_end_correlation_matches_monte_carlo_in_time():
    """end_cross_cov against the sample correlation at every 10th time point (tracking)."""
    problem, plant, ball = throwing.throw_task()
    opt = solve(problem)
    track = solve(throwing.tracking_task(opt.x_mean[:, plant.index["pos"]], plant)[0])
    st = throwing.throw_stats(track, plant, ball)
    x = simulate(track, 1500, np.random.default_rng(5)).x[:, :, plant.index["pos"]]
    for t in range(0, track.N, 10):
        r = np.mean([np.corrcoef(x[:, t, i], x[:, -1, i])[0, 1] for i in range(2)])
        # 1,500 trials: s.e. of r below 0.026 per axis; 0.1 is about 5 s.e. of the mean of two
        assert r == pytest.approx(st["corr"][t], abs=0.1)
