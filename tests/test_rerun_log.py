"""Rerun recordings of trial batches (mjofc.tasks.outputs.rerun_log): write, read back with rerun's
own reader (the recording and its blueprint), compare."""

import numpy as np
import pytest

from mjofc.tasks.analysis.reach_metrics import lateral_position
from mjofc.tasks.outputs.rerun_log import MAX_SCALARS, log_trials, read_blueprint, read_recording

TRIALS, N, NX, M = 3, 40, 4, 2
STATE_NAMES = ["q_shoulder", "q_elbow", "dq shoulder", "dq/elbow"]
HANDS = ["left_hand", "right_hand"]
CONTROLS = ["shoulder", "elbow"]


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(1)
    t = np.arange(N) * 0.01
    # two hands reaching forward (+y) from x = -0.1 and x = +0.1, with noise
    start = np.array([[-0.1, 0.3, 0.0], [0.1, 0.3, 0.0]])
    forward = np.linspace(0.0, 0.1, N)[None, :, None, None] * np.array([0.0, 1.0, 0.0])
    noise = rng.normal(scale=0.002, size=(TRIALS, N, 2, 3))
    noise[:, 0] = 0.0  # every trial starts at the start points
    hand = start + forward + np.cumsum(noise, axis=1)
    hand[..., 2] = 0.0
    x = rng.normal(size=(TRIALS, N, NX))
    return dict(
        t=t,
        hand_pos=hand,
        hand_vel=rng.normal(size=hand.shape),
        targets=np.broadcast_to(start + [0.0, 0.1, 0.0], (TRIALS, N, 2, 3)).copy(),
        x=x,
        xhat=x + 0.01 * rng.normal(size=x.shape),
        u=rng.normal(size=(TRIALS, N - 1, M)),
        muscle_force=rng.normal(size=(TRIALS, N, M)),
        perturbation=rng.normal(size=(TRIALS, N, 2, 3)),
        gains=rng.normal(size=(N - 1, M, NX)),
    )


@pytest.fixture(scope="module")
def written(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "batch.rrd"
    out = log_trials(path, state_names=STATE_NAMES, app_id="mjofc-test", hand_names=HANDS, control_names=CONTROLS,
                     state_groups={"angles": ["q_shoulder", "q_elbow"]}, **data)
    assert out.path == path and path.stat().st_size > 0
    assert [p.name for p in path.parent.iterdir()] == ["batch.rrd"]  # no temp file left
    return out


@pytest.fixture(scope="module")
def recording(written):
    return read_recording(written.path)


def test_entity_paths_use_the_model_names(recording):
    paths = recording["entity_paths"]
    assert recording["application_id"] == "mjofc-test"
    assert "t" in recording["timelines"]
    for k in range(TRIALS):
        for sub in ("hand", "hand/path", "target", "perturbation", "u/shoulder", "u/elbow",
                    "muscle_force/shoulder", "muscle_force/elbow",  # muscles named as their actuators
                    "speed/left_hand", "speed/right_hand", "lateral/left_hand", "lateral/right_hand"):
            assert f"trials/{k}/{sub}" in paths
        for name in ("q_shoulder", "q_elbow", "dq_shoulder", "dq_elbow"):  # sanitised names
            assert f"trials/{k}/x/{name}" in paths and f"trials/{k}/xhat/{name}" in paths
    for p in ("mean/hand", "mean/hand_sd", "mean/position/left_hand/x", "mean/position_sd/right_hand/y",
              "mean/speed/right_hand", "mean/lateral/left_hand", "gains/L/shoulder/q_shoulder",
              "gains/L/elbow/dq_elbow"):
        assert p in paths
    assert not any("/0_0" in p or "h0_" in p or p.endswith("/u/0") for p in paths)  # no indices for names


def test_scalar_values_round_trip(recording, data):
    t = data["t"]
    s = recording["scalars"]["trials/1/u/shoulder"]
    np.testing.assert_allclose(s.t, t[:-1], atol=1e-9)  # u has N-1 steps
    np.testing.assert_array_equal(s.values, data["u"][1, :, 0])
    s = recording["scalars"]["trials/2/x/dq_elbow"]
    np.testing.assert_allclose(s.t, t, atol=1e-9)
    np.testing.assert_array_equal(s.values, data["x"][2, :, 3])
    np.testing.assert_array_equal(recording["scalars"]["trials/0/xhat/q_elbow"].values, data["xhat"][0, :, 1])
    np.testing.assert_array_equal(recording["scalars"]["trials/0/muscle_force/elbow"].values,
                                  data["muscle_force"][0, :, 1])
    np.testing.assert_array_equal(recording["scalars"]["gains/L/elbow/dq_shoulder"].values, data["gains"][:, 1, 2])


def test_speed_and_lateral_deviation(recording, data):
    speed = np.linalg.norm(data["hand_vel"], axis=-1)
    np.testing.assert_allclose(recording["scalars"]["trials/2/speed/right_hand"].values, speed[2, :, 1])
    np.testing.assert_allclose(recording["scalars"]["mean/speed/left_hand"].values, speed.mean(0)[:, 0])
    lat = lateral_position(data["hand_pos"][:, :, 0], data["targets"][:, -1, 0])
    np.testing.assert_allclose(recording["scalars"]["trials/1/lateral/left_hand"].values, lat[1])
    np.testing.assert_allclose(recording["scalars"]["mean/lateral/left_hand"].values, lat.mean(0))


def test_one_target_for_two_hands_measures_each_hand_along_the_cursor_direction(data, tmp_path):
    """One cursor at the mean of the hands: each hand's line runs from its own start parallel to
    the cursor's start-target line (here +y), so the lateral deviation is each hand's x drift."""
    cursor_target = np.broadcast_to([0.0, 0.4, 0.0], (TRIALS, N, 1, 3))  # 0.1 m ahead of the hands' mean start
    rec = read_recording(log_trials(tmp_path / "one.rrd", t=data["t"], hand_pos=data["hand_pos"],
                                    targets=cursor_target, hand_names=HANDS, blueprint=False))
    hand = data["hand_pos"]
    drift_x = hand[:, :, 1, 0] - hand[:, :1, 1, 0]  # +y motion: right of it is +x
    np.testing.assert_allclose(rec["scalars"]["trials/0/lateral/right_hand"].values, drift_x[0], atol=1e-12)


def test_hands_speed_from_positions_when_no_velocity_is_given(data, tmp_path):
    rec = read_recording(log_trials(tmp_path / "v.rrd", t=data["t"], hand_pos=data["hand_pos"], blueprint=False))
    expected = np.linalg.norm(np.gradient(data["hand_pos"], data["t"], axis=1), axis=-1)
    np.testing.assert_allclose(rec["scalars"]["trials/0/speed/hand1"].values, expected[0, :, 1])


def test_points_and_batch_mean(recording, data):
    hand = data["hand_pos"]
    np.testing.assert_allclose(recording["scalars"]["mean/position/right_hand/y"].values, hand.mean(0)[:, 1, 1])
    np.testing.assert_allclose(recording["scalars"]["mean/position_sd/left_hand/x"].values,
                               hand.std(0, ddof=1)[:, 0, 0])
    pts = recording["components"][("trials/1/hand", "Points3D:positions")]
    assert pts.values.shape == (N, 2, 3)
    np.testing.assert_allclose(pts.values[:, 1], hand[1, :, 1], atol=1e-6)  # stored as float32
    arrows = recording["components"][("trials/0/perturbation", "Arrows3D:vectors")]
    np.testing.assert_allclose(arrows.values[:, 0], 0.01 * data["perturbation"][0, :, 0], atol=1e-6)


def test_blueprint_is_saved_in_the_recording(written, recording):
    """Read back from the .rrd with rerun's reader: a 3-D view of the hands, targets and forces,
    time series of speed, lateral deviation, commands, and true-versus-estimated states; every
    panel selects entities the recording holds."""
    bp = read_blueprint(written.path)
    assert bp is not None and bp["application_id"] == "mjofc-test"
    views = bp["views"]
    top = views["hands, targets and forces (top view)"]
    assert top["kind"] == "3D" and top["contents"] == ["+ trials/**", "+ mean/**"]
    speed = views["hand speed (m/s), every trial, mean bold"]
    assert speed["kind"] == "TimeSeries"
    assert speed["contents"] == [f"trials/{k}/speed/**" for k in range(TRIALS)] + ["mean/speed/**"]
    assert views["lateral deviation (m, + right of the start-target line)"]["kind"] == "TimeSeries"
    assert views["commands u (trial 0)"]["contents"] == ["trials/0/u/**"]
    assert views["angles: true (thick) vs estimated (trial 0)"]["contents"] == [
        "trials/0/x/q_shoulder", "trials/0/xhat/q_shoulder", "trials/0/x/q_elbow", "trials/0/xhat/q_elbow"]
    paths = recording["entity_paths"]
    for name, view in views.items():
        for query in view["contents"]:
            query = query.lstrip("+ ")
            if query.endswith("/**"):
                assert any(p.startswith(query[:-2]) for p in paths), (name, query)
            else:
                assert query in paths, (name, query)


def test_no_blueprint_when_not_asked(data, tmp_path):
    out = log_trials(tmp_path / "plain.rrd", t=data["t"], hand_pos=data["hand_pos"], blueprint=False)
    assert read_blueprint(out.path) is None and "trials/0/hand" in read_recording(out.path)["entity_paths"]


def test_every_trial_up_to_the_cap_and_max_trials_chooses(data, tmp_path):
    t, hand, u = data["t"], data["hand_pos"], data["u"]
    full = log_trials(tmp_path / "all.rrd", t=t, hand_pos=hand, u=u, blueprint=False)
    assert (full.trials_logged, full.trials, full.max_scalars) == (TRIALS, TRIALS, MAX_SCALARS)
    assert full.describe().startswith(f"{TRIALS} of {TRIALS} trials")
    # one trial's values: hands (points, path, speed) 2 x N x 7 and u N-1 x M; the cap fits two
    per_trial = 2 * N * 7 + (N - 1) * M
    capped = log_trials(tmp_path / "cap.rrd", t=t, hand_pos=hand, u=u, max_scalars=2 * per_trial + 1, blueprint=False)
    assert capped.trials_logged == 2 and "2 of 3 trials" in capped.describe() and "--rerun-trials" in capped.describe()
    rec = read_recording(capped.path)
    assert "trials/1/u/1" in rec["entity_paths"] and "trials/2/hand" not in rec["entity_paths"]
    np.testing.assert_allclose(rec["scalars"]["mean/position/hand0/x"].values, hand.mean(0)[:, 0, 0])  # all trials
    chosen = log_trials(tmp_path / "k.rrd", t=t, hand_pos=hand, u=u, max_trials=1, max_scalars=1, blueprint=False)
    assert (chosen.trials_logged, chosen.max_scalars) == (1, None)
    assert "trials/1/hand" not in read_recording(chosen.path)["entity_paths"]


def test_only_the_chosen_states_are_logged(data, tmp_path):
    out = log_trials(tmp_path / "s.rrd", t=data["t"], hand_pos=data["hand_pos"], x=data["x"], xhat=data["xhat"],
                     gains=data["gains"], state_names=STATE_NAMES, states=["q_elbow"], blueprint=False)
    paths = read_recording(out.path)["entity_paths"]
    assert "trials/0/x/q_elbow" in paths and "trials/0/xhat/q_elbow" in paths
    assert "trials/0/x/q_shoulder" not in paths
    assert "gains/L/0/dq_elbow" in paths  # the gains keep every state's column
    with pytest.raises(ValueError, match="not among the state names"):
        log_trials(tmp_path / "bad.rrd", t=data["t"], hand_pos=data["hand_pos"], x=data["x"],
                   state_names=STATE_NAMES, states=["q_wrist"])


def test_shape_errors(data, tmp_path):
    with pytest.raises(ValueError):
        log_trials(tmp_path / "bad.rrd", t=data["t"], hand_pos=data["hand_pos"], u=data["u"][:, :-5])
    with pytest.raises(ValueError, match="names given for hand_pos"):
        log_trials(tmp_path / "bad.rrd", t=data["t"], hand_pos=data["hand_pos"], hand_names=["hand"])
    assert not (tmp_path / "bad.rrd").exists()


def test_rerun_verifies_the_file(written):
    """rerun's own command line loads and interprets the file, recording and blueprint stores."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    exe = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if exe is None:
        pytest.skip("the rerun command is not installed")
    out = subprocess.run([exe, "rrd", "verify", str(written.path)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "verified without error" in out.stdout + out.stderr, out.stdout + out.stderr
