"""Diedrichsen 2007 on the MuJoCo pair: the builder's structure, the planned reach,
the path spring, the correction measures, the reproductions' claims on ``--plant mujoco``
(gains, Fig. S1, Fig. S3 and the combined one), the video/recording run, divergence and bad
input."""

import json

import numpy as np
import pytest

from mjofc import models
from mjofc.tasks import reproductions
from mjofc.tasks.experiments import bimanual as bm
from mjofc.tasks.experiments import bimanual_runs as br
from mjofc.tasks.experiments import diedrichsen as de
from mjofc.tasks.reproductions.diedrichsen2007 import euclidean, fig_s3, metrics, pair
from mjofc.tasks.runs.bimanual_record import run_and_record

from reproduction_run import check_claim_records

L_SITE, R_SITE = bm.PERTURBED_SITE, bm.OTHER_SITE


@pytest.fixture(scope="module")
def exps():
    return {c: pair.experiment(c) for c in bm.CURSORS}


# --- model ---------------------------------------------------------------------------------
def test_pair_is_two_independent_arms_and_two_cursor_gains_are_block_diagonal(exps):
    exp = exps["two"]
    ix = bm.arm_states(exp)
    lq = exp.lqg
    assert lq.n == 53 and lq.m == 4 and lq.p == 12
    assert set(ix["left"]) | set(ix["right"]) | {lq.blocks["const"].start} == set(range(lq.n))
    cu = {a: [models.actuator_id(exp.model, j) for j in bm.JOINTS[a]] for a in bm.ARMS}
    for a, b in (("left", "right"), ("right", "left")):
        assert lq.time_varying                                # linearized along the mean path
        assert not lq.A[:, ix[a]][:, :, ix[b]].any()          # no coupling between the arms, any step
        assert not lq.B[np.ix_(ix[a], cu[b])].any()
        assert not np.asarray(exp.policy.L)[:, cu[a]][:, :, ix[b]].any()   # exactly zero
    assert bm.offdiag_gain_ratio(exp) == 0.0
    assert bm.offdiag_gain_ratio(exps["one"]) > 0.1
    # second-order muscle: MuJoCo's 40-ms filter and the 40-ms muscle stage
    assert exp.model.actuator_dynprm[:, 0] == pytest.approx([0.04] * 4)
    assert lq.muscle.tau == 0.04
    # sensory chain: three 15-ms filters on joint angle, velocity and torque of each arm
    for sm in lq.sensor_models:
        assert sm.filter_taus == (0.015,) * 3 and len(sm.sensors) == 6


def test_effort_is_the_euclidean_end_point_force_cost(exps):
    exp = exps["one"]
    lin = exp.lqg.lin
    rng = np.random.default_rng(3)
    for arm, cols in (("left", [0, 1]), ("right", [2, 3])):
        J = lin.C[models.sensor_slice(exp.model, f"{arm}_hand_pos")][:2][:, cols]
        for _ in range(3):
            tau = rng.standard_normal(2)
            F = np.linalg.solve(J.T, tau)                       # τ = Jᵀ F
            assert tau @ exp.R[np.ix_(cols, cols)] @ tau == pytest.approx(de.COST["w_u"] * F @ F, rel=1e-12)


def test_planned_reach_is_mirror_symmetric_and_reaches_the_targets(exps):
    for c, exp in exps.items():
        pl, pr = exp.plan[L_SITE], exp.plan[R_SITE]
        np.testing.assert_allclose(pl[:, 0], -pr[:, 0], atol=1e-9)      # mirror images
        np.testing.assert_allclose(pl[:, 1], pr[:, 1], atol=1e-9)
    two = exps["two"]
    for s in (L_SITE, R_SITE):
        assert np.linalg.norm(two.plan[s][-1] - two.goal[s]) < 0.01
    one = exps["one"]
    cursor = (one.plan[L_SITE][-1] + one.plan[R_SITE][-1]) / 2
    assert np.linalg.norm(cursor - one.world_targets()[0]) < 0.015
    # one cursor: the hands splay apart (mirror-symmetric lateral motion leaves the cursor alone)
    assert one.plan[R_SITE][-1, 0] - one.start[R_SITE][0] > 0.05


def test_path_spring_leaves_the_plan_alone_and_resists_deviations(exps):
    exp = exps["two"]
    r = br.field_response(exp, 5.0, bm.STIFFNESS)
    for s in (L_SITE, R_SITE):
        np.testing.assert_array_equal(r.base[s], exp.plan[s])       # no force on the planned path
    spring = bm.plant_perturbations(exp, 0.0, 100.0)[0]
    assert isinstance(spring, bm.PathSpring)
    assert spring.gain(0.3, 2) is not None
    F = spring.force(exp.plan[L_SITE][30] + np.array([[0.01, 0.02, 0.0], [-0.02, 0.0, 0.0]]), None, 0.3)
    np.testing.assert_allclose(F, [[-1.0, 0, 0], [2.0, 0, 0]])       # lateral only, toward the path
    start = bm.plant_perturbations(exp, 0.0, 100.0, anchor="start")[0]
    assert start.anchor == tuple(exp.start[L_SITE]) and start.axis == (1.0, 0.0, 0.0)


def test_correction_measures_are_the_euclidean_definition(exps):
    r = br.field_response(exps["one"], -5.0, bm.STIFFNESS)
    c = br.correction_measures(r)
    vy = r.base_vel[L_SITE][:, 1]
    w = slice(0, int(np.flatnonzero(vy >= 0.1 * vy.max())[-1]) + 1)
    dP = -(r.field[L_SITE][w, 0] - r.base[L_SITE][w, 0])
    dU = -(r.field[R_SITE][w, 0] - r.base[R_SITE][w, 0])
    D0 = -(r.uncorrected[L_SITE][w, 0] - r.base[L_SITE][w, 0])
    assert c.within == pytest.approx(1 - dP.sum() / D0.sum(), rel=1e-12)
    assert c.between == pytest.approx(-dU.sum() / D0.sum(), rel=1e-12)
    assert c.window_s == pytest.approx(r.time[w][-1])


# --- the reproduction ----------------------------------------------------------------------
def test_reproduction_claims_hold_on_mujoco(tmp_path):
    rp = reproductions.get("diedrichsen2007-mujoco")
    assert rp.plants == ("mujoco",)
    with pytest.raises(ValueError, match="runs on plants mujoco"):
        reproductions.run("diedrichsen2007-mujoco", tmp_path / "x", trials=5, plant="linear")
    # 200 noisy trials (the reproduction's count): the Fig. S1 claims' statistics
    res = reproductions.run("diedrichsen2007-mujoco", tmp_path / "m", trials=200, plant="mujoco", quick=True)
    check_claim_records(res.claims)
    saved = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert saved["metrics"].keys() == res.metrics.keys()
    assert {p.name for p in res.figures} == {"gains_mujoco.png", "figS1_mujoco.png", "figS1_mujoco_trials.png",
                                             "euclidean_vs_mujoco.png"}
    assert all(p.stat().st_size > 10_000 for p in res.figures)
    m = res.metrics
    for key in ("offdiag_gain_ratio_one_cursor", "offdiag_gain_ratio_two_cursor", "within_correction_one_cursor",
                "within_correction_two_cursor", "between_correction_one_cursor", "between_correction_two_cursor"):
        assert np.isfinite(m[key])
    # the claims, as numbers
    assert m["offdiag_gain_ratio_two_cursor"] == 0.0 < 0.1 < m["offdiag_gain_ratio_one_cursor"]
    assert m["between_correction_two_cursor"] == 0.0
    assert m["noisy_unperturbed_hand_max_change_two_cursor_leftward_m"] == 0.0
    for d in bm.DIRECTIONS:
        v, se = m[f"trial_between_correction_one_cursor_{d}"], m[f"trial_between_correction_se_one_cursor_{d}"]
        assert v > metrics.N_SE * se > 0
    # the last two L_t (zero altogether) are the only uncoupled ones on the pair
    w, b = bm.gain_norms(pair.experiment("one"))
    assert not w[-2:].any() and np.all(b[:-2] > 1e-6 * w[:-2]) and m["uncoupled_gain_steps_one_cursor"] == 2
    not_ok = [c.text for c in res.claims if not c.ok]
    assert not not_ok, not_ok
    assert m["between_correction_mujoco_over_euclidean_one_cursor"] == pytest.approx(
        m["between_correction_one_cursor"] / m["euclidean_between_correction_one_cursor"], rel=1e-12)
    # the Euclidean numbers are the Euclidean reproduction's
    assert m["euclidean_between_correction_one_cursor"] == euclidean.corrections("one")["between"]



def _run(name, out, *, plant, trials=2):
    res = reproductions.run(name, out, trials=trials, plant=plant, quick=True)
    saved = json.loads((out / "metrics.json").read_text())
    assert saved["plant"] == plant and saved["metrics"].keys() == res.metrics.keys()
    assert res.figures and all(p.stat().st_size > 10_000 for p in res.figures)
    check_claim_records(res.claims)
    return res


def test_gains_on_mujoco_share_the_linear_metrics_and_claims(tmp_path):
    assert reproductions.get("diedrichsen2007-gains").plants == ("linear", "mujoco")
    mj = _run("diedrichsen2007-gains", tmp_path / "m", plant="mujoco")
    lin = _run("diedrichsen2007-gains", tmp_path / "l", plant="linear")
    assert mj.metrics.keys() == lin.metrics.keys()
    assert [c.text for c in mj.claims] == [c.text for c in lin.claims]      # one claim code
    assert {p.name for p in mj.figures} == {"gains_mujoco.png"}
    m = mj.metrics
    assert m["offdiag_gain_ratio_two_cursor"] == 0.0 < 0.1 < m["offdiag_gain_ratio_one_cursor"]
    assert m["offdiag_gain_ratio_one_cursor"] == bm.offdiag_gain_ratio(pair.experiment("one"))
    assert mj.all_held, [c for c in mj.claims if not c.ok]


def test_figS1_on_mujoco_holds_its_claims(tmp_path):
    assert reproductions.get("diedrichsen2007-figS1").plants == ("linear", "mujoco")
    mj = _run("diedrichsen2007-figS1", tmp_path / "m", plant="mujoco", trials=200)
    lin = _run("diedrichsen2007-figS1", tmp_path / "l", plant="linear", trials=3)
    assert mj.metrics.keys() == lin.metrics.keys()
    assert [c.text for c in mj.claims] == [c.text for c in lin.claims]
    assert {p.name for p in mj.figures} == {"figS1_mujoco.png", "figS1_mujoco_trials.png", "euclidean_vs_mujoco.png"}
    m = mj.metrics
    for d in bm.DIRECTIONS:
        # two cursors: the unperturbed hand does not move at all, noise-free or noisy
        assert m[f"between_correction_two_cursor_{d}"] == 0.0
        assert m[f"noisy_unperturbed_hand_max_change_two_cursor_{d}_m"] == 0.0
        # one cursor: it moves against the field (0.041 leftward, 0.065 rightward at the defaults)
        assert m[f"between_correction_one_cursor_{d}"] > 0.01
        assert m[f"noisy_unperturbed_hand_max_change_one_cursor_{d}_m"] > 1e-3
        assert m[f"within_correction_one_cursor_{d}"] > 0.5 and m[f"within_correction_two_cursor_{d}"] > 0.5
    assert m["between_peak_ratio_one_cursor"] > 0.2
    # the same numbers as the pair's own correction runs
    assert m["between_correction_one_cursor"] == pytest.approx(pair.mujoco_corrections("one")["between"], rel=1e-12)
    assert mj.all_held, [c for c in mj.claims if not c.ok]


def test_figS3_on_mujoco_within_rises_and_between_falls_with_stiffness(tmp_path):
    assert reproductions.get("diedrichsen2007-figS3").plants == ("linear", "mujoco")
    res = _run("diedrichsen2007-figS3", tmp_path / "m", plant="mujoco")
    assert {p.name for p in res.figures} == {"figS3_mujoco.png"}
    m = res.metrics
    ks = np.asarray(m["stiffness_values"])
    w, b = np.asarray(m["within_vs_stiffness"]), np.asarray(m["between_vs_stiffness"])
    assert list(ks) == list(fig_s3.STIFFNESS_SWEEP) and len(w) == len(b) == 11
    # as on the Euclidean model: strictly monotone over 0 -> 3200 N/m (0.21 -> 0.99, 0.053 -> 0.0018)
    assert np.all(np.diff(w) > 0) and np.all(np.diff(b) < 0)
    assert w[0] < 0.5 < 0.99 < w[-1] and b[0] > 0.04 > 0.01 > b[-1] > 0
    assert np.all(np.diff(m["within_vs_stiffness_two_cursor"]) > 0)
    assert all(v == 0.0 for v in m["between_vs_stiffness_two_cursor"])
    # the fitted stiffness's point is Fig. S1's number
    i = list(ks).index(bm.STIFFNESS)
    assert w[i] == pytest.approx(pair.mujoco_corrections("one")["within"], rel=1e-12)
    lin = [c.text for c in metrics.figS3_claims(metrics.s3_metrics(ks, fig_s3.sweep(euclidean.sweep_point, ks,
                                                                                   processes=1)))]
    assert [c.text for c in res.claims] == lin                                 # one claim code
    assert max(m["trend_spearman_p"].values()) < 0.01
    # the unperturbed hand's peak displacement relative to the perturbed hand's: 0.145 at k = 0
    # (the softer arm is displaced more), > 0.2 from 50 N/m up; non-zero throughout
    pr = np.asarray(m["between_peak_ratio_vs_stiffness"])
    assert np.all(pr > 0.1)
    assert res.all_held, [(c.text, c.detail) for c in res.claims if not c.ok]


def test_figS3_on_mujoco_refuses_a_divergent_stiffness_and_writes_nothing(tmp_path, monkeypatch):
    # the explicit spring on the 10-ms Euler step diverges between 30,000 and 33,000 N/m
    with pytest.raises(ValueError, match=r"^stiffness = 40000 N/m makes the closed loop diverge"):
        pair.sweep_point(("one", 40000.0))
    monkeypatch.setattr(fig_s3, "STIFFNESS_SWEEP", (0.0, 129.9, 40000.0))
    with pytest.raises(ValueError, match=r"^stiffness = 40000 N/m makes the closed loop diverge"):
        reproductions.run("diedrichsen2007-figS3", tmp_path / "m", plant="mujoco", quick=True)
    assert not (tmp_path / "m" / "metrics.json").exists()


def test_fit_recovers_the_stiffness_on_mujoco(tmp_path):
    """The stiffness fit on the pair: noisy MuJoCo trials at 129.9 N/m, fitted with the pair as the model
    (the same grid-and-refine search as on the Euclidean model). 120 trials: the mean trace's
    sampling error gives the fit a standard error of ~13 N/m (10 %; 4 N/m at 1,000 trials)."""
    res = reproductions.run("diedrichsen2007-fit", tmp_path, plant="mujoco", trials=120, quick=True)
    check_claim_records(res.claims)
    assert res.all_held, [(c.text, c.detail) for c in res.claims]
    m = res.metrics
    assert abs(m["fitted_stiffness"] - 129.9) < 3 * m["fitted_stiffness_se"] and 0 < m["fitted_stiffness_se"] < 129.9


# --- video and recording -------------------------------------------------------------------
def test_run_and_record_writes_a_video_and_a_recording(tmp_path):
    from mjofc.tasks.outputs.rerun_log import read_recording

    video, rrd, summary = tmp_path / "bi.mp4", tmp_path / "bi.rrd", tmp_path / "bi.json"
    out = run_and_record(video, rrd, cursor="one", direction="leftward", trials=3, ghosts=1, summary=summary)
    assert video.stat().st_size > 5_000 and rrd.stat().st_size > 10_000
    assert out["files"] == {"video": str(video), "rerun": str(rrd), "summary": str(summary)}
    assert json.loads(summary.read_text())["between_correction"] == pytest.approx(out["between_correction"])
    assert out["between_correction"] > 0 and out["field_gain_n_s_per_m"] == -bm.FIELD_GAIN
    rec = read_recording(rrd)
    assert {"trials/0/hand", "trials/2/hand", "mean/hand"} <= rec["entity_paths"]
    hand = rec["components"][("trials/0/hand", "Points3D:positions")].values
    assert np.asarray(hand[0]).shape[-2:] == (2, 3)              # both hands


# --- divergence and bad input ----------------------------------------------------------------
@pytest.mark.parametrize("kwargs, name", [(dict(stiffness=1e5), "stiffness"), (dict(field_gain=1000.0), "field_gain")])
def test_divergence_names_the_parameter_and_writes_nothing(tmp_path, exps, kwargs, name):
    k, b = kwargs.get("stiffness", bm.STIFFNESS), kwargs.get("field_gain", bm.FIELD_GAIN)
    with pytest.raises(ValueError, match=rf"^{name} = .* makes the closed loop diverge.*trial 0 at step \d+"):
        br.field_response(exps["two"], b, k)
    with pytest.raises(ValueError, match=rf"^{name} = "):
        br.noisy_trials(exps["two"], b, k, 4, np.random.default_rng(0))
    video, rrd = tmp_path / "v.mp4", tmp_path / "r.rrd"
    with pytest.raises(ValueError, match=rf"^{name} = "):
        run_and_record(video, rrd, trials=2, **kwargs)
    assert not video.exists() and not rrd.exists() and not any(tmp_path.iterdir())


@pytest.mark.parametrize("kwargs, match", [
    (dict(cursor="three"), "cursor"),
    (dict(direction="up"), "direction"),
    (dict(stiffness=-1.0), "stiffness"),
    (dict(stiffness=float("inf")), "stiffness"),
    (dict(field_gain=float("nan")), "field_gain"),
    (dict(field_gain=-5.0), "field_gain .* must be >= 0"),
    (dict(trials=0), "trials"),
    (dict(trials=2.5), "trials"),
])
def test_bad_arguments_are_refused_before_anything_runs(tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_and_record(tmp_path / "v.mp4", tmp_path / "r.rrd", **kwargs)
    assert not any(tmp_path.iterdir())


def test_bad_paths_and_builder_arguments(tmp_path, exps):
    with pytest.raises(ValueError, match="must end in one of .mp4, .gif"):
        run_and_record(tmp_path / "v.avi", None)
    with pytest.raises(ValueError, match="must end in .rrd"):
        run_and_record(None, tmp_path / "r.txt")
    with pytest.raises(ValueError, match="must end in .json"):
        run_and_record(tmp_path / "v.mp4", None, summary=tmp_path / "s.txt")
    with pytest.raises(ValueError, match="video path, a rerun path or both"):
        run_and_record(None, None)
    with pytest.raises(ValueError, match="cursor must be 'one' or 'two'"):
        bm.build("both")
    with pytest.raises(ValueError, match="whole number of time steps"):
        bm.build("two", mt=0.905)
    with pytest.raises(ValueError, match="anchor must be"):
        bm.plant_perturbations(exps["two"], 5.0, 100.0, anchor="wall")
    assert not any(tmp_path.iterdir())


def test_linearizing_along_the_path_puts_the_two_cursor_hands_on_their_targets(exps):
    """Noise-free MuJoCo runs (the plans): the start-posture model ends each hand 5.9 mm from
    its target (posture-dependent dynamics), two passes along the mean path 0.4 mm; the
    model's mean joint path then matches the pair's (deterministic: no tolerance for noise)."""
    def worst(exp):
        return max(np.linalg.norm(p[-1, :2] - exp.goal[s][:2]) for s, p in exp.plan.items())

    start_only = bm.build("two", relinearize=0)
    assert worst(start_only) > 3e-3 and worst(exps["two"]) < 1e-3
    with pytest.raises(ValueError, match="relinearize must be an integer >= 0"):
        bm.build("two", relinearize=-1)


def test_one_cursor_cursor_ends_on_its_target_with_the_cost_along_the_path(exps):
    """One cursor: the hands' mean ends 0.5 mm from the target (10.9 mm with the start-posture
    hand map in the cost) although each hand splays by ~8 cm (the null space of the task)."""
    def cursor_error(exp):
        return np.linalg.norm(np.mean([p[-1, :2] - exp.goal[s][:2] for s, p in exp.plan.items()], axis=0))

    assert cursor_error(exps["one"]) < 1e-3 and cursor_error(bm.build("one", relinearize=0)) > 5e-3
