"""Li, Mazzoni, Song & Qian 2018: the reproductions' claims at reduced trial counts, one policy
(the same object) for every condition, the submovement fitter on known minimum-jerk sums, the
duration criterion on synthetic profiles, and the expected path against the Monte-Carlo mean.

Trial counts are cut (the defaults are the paper's: 1,000 per condition, 4,000 for Fig. 10) to
keep the file well under 90 s on two cores; each tolerance below says why it holds there. Every
run's claims are checked as records (kind, verbatim quote, criterion; a departure within its
recorded range): a departure is tested by its range, never by asserting that the paper's claim
fails."""


import numpy as np
import pytest

from mjofc.controllers.infinite_horizon import expected_path
from mjofc.tasks import reproductions
from mjofc.tasks.analysis import submovements as sm
from mjofc.tasks.reproductions.li2018 import common as rep
from mjofc.tasks.reproductions.li2018.fig6 import blind_conditions

from reproduction_run import check_claim_records, run_checked


def run(name, tmp_path, trials, plant="linear"):
    rep.POLICY_LOG.clear()
    res = run_checked(name, tmp_path / name, trials=trials, plant=plant)
    check_claim_records(res.claims)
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
    c = claim(res, "one policy")
    assert c.kind == "check" and c.held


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


# --- statistics and features ----------------------------------------------------------------------
def test_standard_errors_of_a_mean_and_of_an_sd():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((400, 2000))            # 400 samples of n = 2000 normal draws
    sds = x.std(1, ddof=1)
    se = np.array([rep.sd_se(r)[1] for r in x])
    # the delta-method s.e. of an s.d. is s/√(2n) for a normal sample, and matches the spread of
    # the 400 sample s.d.s (s.e. of that spread ≈ 3.5 %)
    assert se.mean() == pytest.approx(1 / np.sqrt(2 * 2000), rel=0.05)
    assert sds.std(ddof=1) == pytest.approx(se.mean(), rel=0.12)
    m, e = rep.mean_se(np.r_[x[0], np.inf])          # non-finite values are left out
    assert m == pytest.approx(x[0].mean()) and e == pytest.approx(x[0].std(ddof=1) / np.sqrt(2000))
    assert rep.z_score((1.0, 0.3), (0.0, 0.4)) == pytest.approx(2.0)


def _noisy_trials(v, scale, rng, n=300):
    """``n`` trials of the velocity ``v`` plus smooth noise (random 1–3 Hz sinusoids of s.d.
    ``scale``), with their exact accelerations: (trials, T) each."""
    t = np.arange(v.size) * 1e-3
    f = rng.uniform(1, 3, (n, 3, 1))
    ph = rng.uniform(0, 2 * np.pi, (n, 3, 1))
    amp = scale * rng.standard_normal((n, 3, 1))
    w = 2 * np.pi * f
    return (v + (amp * np.sin(w * t + ph)).sum(1),
            np.gradient(v, 1e-3) + (amp * w * np.cos(w * t + ph)).sum(1))


def test_velocity_features_see_a_second_peak_and_a_plateau_not_the_noise():
    """Peaks and plateaus of the trial mean count above 3 s.e.: a plateau (a shoulder while the
    hand decelerates) is seen in a single-peaked profile, and neither feature is counted where
    the trials' noise could make it."""
    t = np.arange(0, 1.0, 1e-3)
    rng = np.random.default_rng(0)
    smooth = sm.pulse_sum(t, [[0.0, 0.6, 0.5]])
    second = sm.pulse_sum(t, [[0.0, 0.5, 0.4], [0.35, 0.4, 0.15]])     # second peak: prominence 0.13 m/s
    plateau = sm.pulse_sum(t, [[0.0, 0.5, 0.4], [0.2, 0.5, 0.12]])     # shoulder: 1.4 m/s² of 8 decel
    for v, peaks, shoulders in ((smooth, 1, 0), (second, 2, 0), (plateau, 1, 1)):
        f = rep.velocity_features(*_noisy_trials(v, 0.01, rng))
        assert (len(f["peaks"]), len(f["shoulders"])) == (peaks, shoulders)
        assert rep.single_smooth_peak(f) == (peaks == 1 and shoulders == 0)
    # noise whose trial mean has an s.e. above a third of the feature: not counted
    for v in (second, plateau):
        f = rep.velocity_features(*_noisy_trials(v, 2.0, rng))
        assert (len(f["peaks"]), len(f["shoulders"])) == (1, 0), f
        assert 3 * f["velocity_se"] > 0.13 or 3 * f["acceleration_se"] > 1.4


# --- reproductions ------------------------------------------------------------------------------
def test_fig1_3_terminal_vision_matters_with_one_policy(tmp_path):
    res, log = run("li2018-fig1-3", tmp_path, 300)
    m = res.metrics
    assert_one_policy(res, log, "arm", 4)
    # half path of the exact expected full-vision path against the 300-trial mean's crossing
    # (the value itself moves by a few ms with where the gain iteration stops: the steady-state
    # cost leaves the transient policy flat along directions the noise barely excites)
    assert 0.1 < m["half_path_time_s"] < 0.3
    assert abs(m["half_path_time_mc_s"] - m["half_path_time_s"]) <= 0.005
    # terminal vision is more accurate than initial vision (1,000 trials: 19 s.e.; ≈ 10 s.e. at
    # 300), and the pairs are similar (1,000 trials: 1.5 s.e. each)
    assert claim(res, "more accurate than initial").held
    assert claim(res, "terminal similar to full").held
    assert 1.6 < m["endpoint_sd_none"] / m["endpoint_sd_full"] < 2.5
    # Fig. 3: the gap is smaller for slow trials. The claim needs 3 s.e. (default run, 1,000
    # trials: 3.9 s.e.); at 300 trials the difference is expected at ≈ 3.9·√0.3 ≈ 2 s.e., so only
    # its direction is asserted here
    gap = claim(res, "smaller for slow trials")
    assert gap.kind == "paper" and m["endpoint_sd_gap_difference_se"] > 0
    assert m["endpoint_sd_gap_fast"] > m["endpoint_sd_gap_slow"]
    assert m["endpoint_sd_gap_fast"] > 0 and m["endpoint_sd_gap_slow"] > 0
    assert m["endpoint_sd_gap_fast_at_1s"] > 0 and m["endpoint_sd_gap_slow_at_1s"] > 0
    assert m["n_fast_full"] > 5 and m["n_slow_full"] > 5


def test_fig4_5_jumps_with_one_policy(tmp_path):
    res, log = run("li2018-fig4-5", tmp_path, 200)
    m = res.metrics
    assert_one_policy(res, log, "arm", 10)
    assert m["jump_times_s"] == [0.0, 0.1, 0.2, 0.3, 0.4]
    # peaks and plateaus of the mean profile count above 3 s.e. of the trial mean (≈ 2 % of the
    # peak velocity at 200 trials); the late-jump features stand out by 2.7–19 % (1,000 trials)
    assert claim(res, "single smooth peak").held
    assert claim(res, "late far jumps").held and claim(res, "late near jumps").held
    assert m["mean_velocity_peaks_far"][3:] == [2, 2]
    # late jumps take ≥ 90 ms longer; the s.e. of a 200-trial mean duration is ≈ 6 ms
    assert claim(res, "take longer").held
    assert all(c.held for c in res.claims if c.kind in ("paper", "check"))


def test_fig6_undetected_jump_is_corrected(tmp_path):
    res, log = run("li2018-fig6", tmp_path, 300)
    m = res.metrics
    assert_one_policy(res, log, "arm", 2)
    # the mean end points (s.e. ≈ 0.5 mm at 300 trials) do not differ by 3 s.e. with and
    # without the 50-mm jump; both mean profiles are single-peaked without a plateau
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
    # late jumps need ≥ 0.35 more submovements per trial (1,000 trials: 2.27, 2.38, 2.41, 2.76,
    # 2.91); the s.e. of a 60-trial mean is ≈ 0.06
    assert claim(res, "later jumps").held
    # "all profiles need multiple submovements" is a departure (2 of 5,000 default-run profiles
    # take one pulse): its count lies in the range its record allows at 300 profiles
    one = claim(res, "every profile")
    assert one.kind == "departure" and one.measured == sum(m["one_pulse_profiles"])
    assert one.expected[0] == 0 and one.expected[1] >= 1
    # the speed groups hold 10–30 trials each here: only the extremes are compared (1,000 trials:
    # fast 2.00 vs slow 2.46; s.e. ≤ 0.1 each at these group sizes); the full ordering is the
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
    assert claim(res, "turn to the jumped targets").held
    # the printed model's mean speed has no second peak and no shoulder at any jump time: a
    # departure, whose measured feature count is its record's (checked by check_claim_records)
    printed = claim(res, "irregular mean speed for later jumps (printed")
    assert printed.kind == "departure" and printed.measured == sum(m["speed_features"]) == 0
    # the sensitivity run (Q position × 10⁴) reaches at the paper's time scale (about a second,
    # not the printed model's 13 s), and its speed shape is judged by the same criterion
    sens = m["sensitivity_q_position_x1e4"]
    assert all(500 < d < 2000 for d in sens["duration_ms"])
    assert all(t < 0.3 for t in sens["peak_speed_time_s"])          # printed model: ≈ 0.4 s
    assert sens["growth_rate_vision_off_per_s"] < 0 and "diverged" not in sens   # its hand-invisible loop is stable
    assert claim(res, "sensitivity run").held == (sens["speed_features"][-1] > sens["speed_features"][0])
    # the printed point mass reaches in ~13 s (module docstring): pinned so that a change of the
    # model shows up here
    assert all(d > 5000 for d in m["duration_ms"])
    assert m["final_lateral_m"] == pytest.approx([-x for x in m["final_lateral_down_m"]], abs=1e-6)  # up/down mirror images
    # the 200-trial average agrees with the expected path: position s.e. ≤ 1.5 cm per trace
    assert m["mc_expected_max_deviation_m"] < 0.07
    assert claim(res, "follow the expected path").kind == "check"


def test_fig10_speed_features_see_a_shoulder():
    """The Fig. 10 speed measure counts a shoulder (a plateau in a single-peaked speed) and a
    second peak, and nothing in one smooth peak."""
    from mjofc.tasks.reproductions.li2018.fig10 import more_irregular, speed_features
    t = np.arange(0, 1.2, 1e-3)
    smooth = sm.pulse_sum(t, [[0.0, 0.6, 0.3]])
    shoulder = sm.pulse_sum(t, [[0.0, 0.5, 0.3], [0.25, 0.5, 0.08]])
    double = sm.pulse_sum(t, [[0.0, 0.4, 0.3], [0.35, 0.4, 0.15]])
    f = [speed_features(v, t.size - 1) for v in (smooth, shoulder, double)]
    assert [(len(x["peaks"]), len(x["shoulders"])) for x in f] == [(1, 0), (1, 1), (2, 0)]
    assert [x["features"] for x in f] == [0, 1, 1]
    assert more_irregular([0, 0, 1]) and more_irregular([0, 1, 2])
    assert not more_irregular([0, 0, 0]) and not more_irregular([1, 0, 1])


def test_fig6_on_the_mujoco_plant_with_the_same_policy(tmp_path):
    """`--plant mujoco`: the same fixed policy on the MJCF single-joint arm (tasks/sim/li_mujoco)."""
    res = reproductions.run("li2018-fig6", tmp_path / "mj", trials=60, seed=0, plant="mujoco", quick=True)
    check_claim_records(res.claims)
    assert res.all_held, [(c.text, c.detail) for c in res.claims if not c.ok]


def test_fig10_on_the_mujoco_point_mass_with_the_same_policy(tmp_path):
    """`--plant mujoco`: the printed point mass as MJCF (damping 10, muscle τ 50 ms) in closed
    loop follows the linear model's expected path (the check's Bonferroni bound, family-wise
    p = 0.01)."""
    res, log = run("li2018-fig10", tmp_path, 60, plant="mujoco")
    assert_one_policy(res, log, "point_mass", 6)
    assert res.metrics["plant"] == "mujoco"
    assert claim(res, "mujoco plant").held and claim(res, "mujoco plant").kind == "check"
