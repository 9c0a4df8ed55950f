"""Li, Mazzoni, Song & Qian 2018: the reproductions' claims at reduced trial counts, one policy
(the same object) for every condition, the submovement fitter on known minimum-jerk sums, the
duration criterion on synthetic profiles, and the expected path against the Monte-Carlo mean.

Trial counts are cut (the defaults are the paper's: 1,000 per condition, 4,000 for Fig. 10) to
keep the file well under 90 s on two cores; each tolerance below says why it holds there."""


import numpy as np
import pytest

from mjofc.controllers.infinite_horizon import expected_path
from mjofc.tasks import reproductions
from mjofc.tasks.analysis import submovements as sm
from mjofc.tasks.reproductions.li2018 import common as rep
from mjofc.tasks.reproductions.li2018.fig6 import blind_conditions

from reproduction_run import run_checked


def run(name, tmp_path, trials, plant="linear"):
    rep.POLICY_LOG.clear()
    res = run_checked(name, tmp_path / name, trials=trials, plant=plant)
    return res, list(rep.POLICY_LOG)


def claim(res, words):
    found = [c for c in res.claims if words in c.text]
    assert len(found) == 1, [c.text for c in res.claims]
    return found[0]


def assert_one_policy(res, log, plant, n_conditions):
    """Every condition was simulated with the very same policy object (quick runs stay in this
    process), and the reproduction says so."""
    pol = rep.policy(plant)
    assert len(log) == n_conditions
    assert {i for _, i, _ in log} == {id(pol)}
    assert {f for *_, f in log} == {rep.fingerprint(pol)} == {res.metrics["policy_fingerprint"]}
    assert claim(res, "one policy").held


# --- duration criterion ------------------------------------------------------------------------
def test_duration_criterion_on_a_synthetic_profile():
    dt = 1e-3
    t = np.arange(0, 1.0, dt)

    def profile(dip_ms):
        s = np.full(t.size, 0.01)           # at rest below 0.05 m/s before onset (not an end)
        s[(t >= 0.05) & (t < 0.30)] = 0.5
        s[(t >= 0.30) & (t < 0.30 + dip_ms / 1e3)] = 0.02   # a pause of dip_ms
        s[(t >= 0.30 + dip_ms / 1e3) & (t < 0.50)] = 0.3
        return s

    # a 30-ms pause is not an end; the hand stops at 0.5 s (start of the 40-ms quiet window)
    assert sm.movement_duration(profile(30), dt, threshold=0.05) == pytest.approx(0.50)
    # a 40-ms pause is
    assert sm.movement_duration(profile(40), dt, threshold=0.05) == pytest.approx(0.30)
    # the sign of a velocity does not matter (speed), and rows are independent
    rows = np.stack([profile(30), -profile(40), np.full(t.size, 0.3), np.zeros(t.size)])
    d = sm.movement_durations(rows, dt, threshold=0.05)
    np.testing.assert_allclose(d[:2], [0.50, 0.30])
    assert np.isnan(d[2]) and np.isnan(d[3])   # never settles / never moves
    # settling in the last 39 ms of the record is not yet an end
    late = np.full(t.size, 0.3)
    late[-39:] = 0.0
    assert np.isnan(sm.movement_duration(late, dt, threshold=0.05))
    with pytest.raises(ValueError, match="trials, T"):
        sm.movement_durations(profile(30), dt, threshold=0.05)


# --- submovement fitter -------------------------------------------------------------------------
T = np.arange(0, 1.0, 1e-3)
PULSES = np.array([[0.02, 0.40, 0.30],     # onset s, duration s, amplitude m
                   [0.30, 0.30, 0.10],
                   [0.55, 0.25, -0.03]])   # one pulse back (overshoot correction)


def test_pulse_is_minimum_jerk_with_its_amplitude_as_area():
    v = sm.minimum_jerk_pulse(T, 0.1, 0.4, 0.3)
    assert v.sum() * 1e-3 == pytest.approx(0.3, rel=1e-6)
    assert v.max() == pytest.approx(0.3 * sm.PEAK / 0.4, rel=1e-4)
    assert T[v.argmax()] == pytest.approx(0.3, abs=1e-3)
    assert not v[(T < 0.1) | (T > 0.5)].any()


def test_variance_explained_is_r_squared():
    v = sm.pulse_sum(T, PULSES)
    assert sm.variance_explained(v, v) == 1.0
    assert sm.variance_explained(v, np.full_like(v, v.mean())) == pytest.approx(0.0)
    fit = sm.pulse_sum(T, PULSES[:2])
    sse, sst = np.sum((v - fit) ** 2), np.sum((v - v.mean()) ** 2)
    assert sm.variance_explained(v, fit) == pytest.approx(1 - sse / sst)


def test_fitter_recovers_number_and_parameters_of_known_pulses():
    v = sm.pulse_sum(T, PULSES)
    # each pulse is needed for 99 %: two of them explain 97.9 % only
    assert sm.variance_explained(v, sm.pulse_sum(T, PULSES[:2])) < 0.99
    d = sm.decompose(T, v)
    assert d.n == 3 and d.vaf > 0.9999
    np.testing.assert_allclose(d.params, PULSES, atol=1e-4)
    # with measurement noise (s.d. 0.2 % of the peak): same count, parameters to ~1 ms / 1 %
    noisy = v + 0.002 * np.random.default_rng(0).standard_normal(T.size)
    d = sm.decompose(T, noisy)
    assert d.n == 3
    np.testing.assert_allclose(d.params[:, :2], PULSES[:, :2], atol=2e-3)
    np.testing.assert_allclose(d.params[:, 2], PULSES[:, 2], rtol=0.02)
    # one pulse is one submovement
    single = sm.decompose(T, sm.pulse_sum(T, PULSES[:1]))
    assert single.n == 1
    np.testing.assert_allclose(single.params, PULSES[:1], atol=1e-5)


def test_fitter_adds_motion_in_the_direction_of_the_velocity():
    # a skewed forward profile (gamma-like) is fitted with forward pulses only, no cancelling
    # forward/backward pair
    v = (T / 0.1) ** 2 * np.exp(-T / 0.1)
    d = sm.decompose(T, v)
    assert d.n >= 2 and d.vaf >= 0.99
    assert np.all(d.params[:, 2] > 0)


def test_fitter_stops_at_the_criterion():
    weak = PULSES.copy()
    weak[2, 2] = 0.003          # explains 0.02 % of the variance: below the 1 % left to explain
    d = sm.decompose(T, sm.pulse_sum(T, weak))
    assert d.n == 2 and d.vaf >= 0.99
    assert sm.decompose(T, sm.pulse_sum(T, weak), criterion=0.99999).n == 3


def test_fitter_rejects_bad_input():
    with pytest.raises(ValueError, match="constant"):
        sm.decompose(T, np.ones_like(T))
    with pytest.raises(ValueError, match="one length"):
        sm.decompose(T, T[:-1])
    with pytest.raises(ValueError, match="criterion"):
        sm.decompose(T, sm.pulse_sum(T, PULSES), criterion=1.0)
    with pytest.raises(ValueError, match="plant"):
        rep.policy("two_link")


# --- the one policy and its expected path -------------------------------------------------------
def test_policy_is_solved_once_per_plant():
    assert rep.policy("arm") is rep.policy("arm")
    assert rep.policy.cache_info().misses <= 2


def test_expected_path_is_the_monte_carlo_mean():
    """The noise-free recursion of expected_path is the mean of simulate_sde (gates and a jump
    included): 400 trials, every time point within 5 s.e. (about 1,200 correlated points)."""
    pol = rep.policy("arm")
    cond = blind_conditions()[1]
    res = rep._simulate_condition((pol, cond, 400, [7], "arm", "linear"))
    X = expected_path(pol, cond.x0, cond.duration, dt=rep.DT, gates=cond.gates, jumps=cond.jumps)
    for mc, ex in ((res["e"], rep.F * X[:, 0]), (res["v"], rep.F * X[:, 1])):
        se = mc.std(0, ddof=1) / np.sqrt(mc.shape[0])
        assert np.all(np.abs(mc.mean(0) - ex) <= 5 * se + 1e-9)


# --- reproductions ------------------------------------------------------------------------------
def test_fig1_3_terminal_vision_matters_with_one_policy(tmp_path):
    res, log = run("li2018-fig1-3", tmp_path, 300)
    m = res.metrics
    assert_one_policy(res, log, "arm", 4)
    # half path of the expected full-vision path; the 300-trial mean crosses within a few ms
    assert m["half_path_time_s"] == pytest.approx(0.191, abs=2e-3)
    assert abs(m["half_path_time_mc_s"] - m["half_path_time_s"]) <= 0.005
    # terminal ≈ full < initial ≈ none: the pairs are two-fold apart and differ within a pair by
    # ≤ 5 % at 1,000 trials; at 300 trials one s.d. has a 4 % s.e., so the claim's 20 % band is
    # > 3 s.e. of a within-pair difference
    assert claim(res, "terminal ≈ full").held
    assert 1.6 < m["endpoint_sd_none"] / m["endpoint_sd_full"] < 2.5
    # Fig. 3, end points at each trial's movement end: the gap is smaller for slow trials. At 300
    # trials the fast groups hold 17–36 trials; over seeds 0–4 the fast gap is 9.5–17.1 mm and
    # the slow one 7.7–8.3 mm (1,000 trials: 15.0 vs 9.6 mm), so seed 0 (15.0 vs 8.2) is not a
    # lucky draw. At 1 s the gaps are equal within noise (reported, not claimed; module doc).
    assert claim(res, "smaller for slow trials").held
    assert m["endpoint_sd_gap_fast"] > 0 and m["endpoint_sd_gap_slow"] > 0
    assert m["endpoint_sd_gap_fast_at_1s"] > 0 and m["endpoint_sd_gap_slow_at_1s"] > 0
    assert m["n_fast_full"] > 5 and m["n_slow_full"] > 5


def test_fig4_5_jumps_with_one_policy(tmp_path):
    res, log = run("li2018-fig4-5", tmp_path, 200)
    m = res.metrics
    assert_one_policy(res, log, "arm", 10)
    assert m["jump_times_s"] == [0.0, 0.1, 0.2, 0.3, 0.4]
    # peaks and plateaus come from the mean profile: at 200 trials its s.e. is < 0.5 % of the
    # peak, below the 1 % prominence guard; late-jump features stand out by ≥ 8 % (module doc)
    assert claim(res, "single smooth peak").held
    assert claim(res, "late far jumps").held and claim(res, "late near jumps").held
    assert m["mean_velocity_peaks_far"][3:] == [2, 2]
    # late jumps take ≥ 50 ms longer; the s.e. of a 200-trial mean duration is ≈ 6 ms
    assert claim(res, "take longer").held
    assert all(c.held for c in res.claims)


def test_fig6_undetected_jump_is_corrected(tmp_path):
    res, log = run("li2018-fig6", tmp_path, 300)
    m = res.metrics
    assert_one_policy(res, log, "arm", 2)
    # the mean end point's s.e. is ≈ 0.5 mm at 300 trials, far inside the 5-mm (10 % of the
    # jump) tolerance; durations differ by < 1 % against the claim's 10 %
    assert claim(res, "corrected").held and claim(res, "similar").held
    assert abs(m["final_bias_jump_m"]) < 0.005
    assert m["velocity_profile_correlation"] > 0.98


def test_fig7_9_submovements_with_one_policy(tmp_path):
    res, log = run("li2018-fig7-9", tmp_path, 60)
    m = res.metrics
    assert_one_policy(res, log, "arm", 5)
    assert m["jump_times_s"] == [0.0, 0.1, 0.2, 0.3, 0.4]
    assert all(f == 0 for f in m["fits_below_criterion"])
    assert all(sum(h) == 60 for h in m["submovement_histograms"])
    # late jumps need ≥ 0.35 more submovements per trial (1,000 trials: 2.27, 2.39, 2.41, 2.77,
    # 2.90); the s.e. of a 60-trial mean is ≈ 0.06
    assert claim(res, "later jumps").held
    # nearly every profile, the no-jump ones included, needs more than one submovement at 99 %
    # (3 of the 5,000 default-run profiles take one pulse; the claim's 0.5 % per condition is a
    # 1,000-trial bound — one such trial among 60 would be 1.7 % — so here: at most one of 300)
    assert sum(h[1] for h in m["submovement_histograms"]) <= 1
    # the speed groups hold 10–30 trials each here: only the extremes are compared (1,000 trials:
    # fast 2.01 vs slow 2.46; s.e. ≤ 0.1 each at these group sizes); the full ordering is the
    # default run's claim
    assert m["mean_submovements_slow"] > m["mean_submovements_fast"]
    assert m["n_fast"] + m["n_medium"] + m["n_slow"] == 60


def test_fig10_point_mass_with_one_policy(tmp_path):
    res, log = run("li2018-fig10", tmp_path, 200)
    m = res.metrics
    assert_one_policy(res, log, "point_mass", 6)
    assert m["jump_times_ms"] == [100, 200, 300]
    # the metrics come from the expected path (no trial-count dependence): the later the jump,
    # the larger the heading change and the duration, and the paths end near the new targets
    assert claim(res, "sharper turns").held
    assert claim(res, "longer durations").held
    assert claim(res, "end at the jumped targets").held
    # the mean speed stays unimodal for every jump time: that claim of the paper does not come
    # out of the printed plant
    assert not claim(res, "irregular").held
    # the printed point mass reaches in ~13 s (module docstring): pinned so that a change of the
    # model shows up here
    assert all(d > 5000 for d in m["duration_ms"])
    assert m["final_lateral_m"] == pytest.approx([-x for x in m["final_lateral_down_m"]], abs=1e-6)  # up/down mirror images
    # the 200-trial average agrees with the expected path: position s.e. ≤ 1.5 cm per trace
    assert m["mc_expected_max_deviation_m"] < 0.07


def test_fig6_on_the_mujoco_plant_with_the_same_policy(tmp_path):
    """`--plant mujoco`: the same fixed policy on the MJCF single-joint arm (tasks/sim/li_mujoco)."""
    res = reproductions.run("li2018-fig6", tmp_path / "mj", trials=60, seed=0, plant="mujoco", quick=True)
    assert res.all_held, [(c.text, c.detail) for c in res.claims if not c.held]


def test_fig10_on_the_mujoco_point_mass_with_the_same_policy(tmp_path):
    """`--plant mujoco`: the printed point mass as MJCF (damping 10, muscle τ 50 ms) in closed
    loop follows the linear model's expected path within the claim's 5 s.e. (module constant)."""
    res, log = run("li2018-fig10", tmp_path, 60, plant="mujoco")
    assert_one_policy(res, log, "point_mass", 6)
    assert res.metrics["plant"] == "mujoco"
    assert claim(res, "mujoco plant").held
