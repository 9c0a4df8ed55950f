"""Rerun recordings of trial batches (mjofc.tasks.outputs.rerun_log): write, read back, compare."""

import numpy as np
import pytest

from mjofc.tasks.outputs.rerun_log import log_trials, read_recording

TRIALS, N, NX, M = 3, 40, 4, 2
STATE_NAMES = ["q_shoulder", "q_elbow", "dq shoulder", "dq/elbow"]


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(1)
    t = np.arange(N) * 0.01
    hand = np.cumsum(rng.normal(scale=0.01, size=(TRIALS, N, 3)), axis=1)
    x = rng.normal(size=(TRIALS, N, NX))
    return dict(
        t=t,
        hand_pos=hand,
        targets=np.broadcast_to([0.1, 0.4, 0.0], (TRIALS, N, 3)).copy(),
        x=x,
        xhat=x + 0.01 * rng.normal(size=x.shape),
        u=rng.normal(size=(TRIALS, N - 1, M)),
        muscle_force=rng.normal(size=(TRIALS, N, M)),
        perturbation=rng.normal(size=(TRIALS, N, 1, 3)),
        gains=rng.normal(size=(N - 1, M, NX)),
    )


@pytest.fixture(scope="module")
def recording(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "batch.rrd"
    out = log_trials(path, state_names=STATE_NAMES, app_id="mjofc-test", **data)
    assert out == path and path.stat().st_size > 0
    assert [p.name for p in path.parent.iterdir()] == ["batch.rrd"]  # no temp file left
    return read_recording(path)


def test_entity_paths(recording):
    paths = recording["entity_paths"]
    assert recording["application_id"] == "mjofc-test"
    assert "t" in recording["timelines"]
    for k in range(TRIALS):
        for sub in ("hand", "hand/path", "target", "perturbation", "u/0", "u/1",
                    "muscle_force/0", "muscle_force/1"):
            assert f"trials/{k}/{sub}" in paths
        for name in ("q_shoulder", "q_elbow", "dq_shoulder", "dq_elbow"):  # sanitised names
            assert f"trials/{k}/x/{name}" in paths and f"trials/{k}/xhat/{name}" in paths
    for p in ("mean/hand", "mean/hand_sd", "mean/hand/x", "mean/hand_sd/y", "gains/L/0_0",
              f"gains/L/{M - 1}_{NX - 1}"):
        assert p in paths


def test_scalar_values_round_trip(recording, data):
    t = data["t"]
    s = recording["scalars"]["trials/1/u/0"]
    np.testing.assert_allclose(s.t, t[:-1], atol=1e-9)  # u has N-1 steps
    np.testing.assert_array_equal(s.values, data["u"][1, :, 0])
    s = recording["scalars"]["trials/2/x/dq_elbow"]
    np.testing.assert_allclose(s.t, t, atol=1e-9)
    np.testing.assert_array_equal(s.values, data["x"][2, :, 3])
    np.testing.assert_array_equal(recording["scalars"]["trials/0/xhat/q_elbow"].values,
                                  data["xhat"][0, :, 1])
    np.testing.assert_array_equal(recording["scalars"]["trials/0/muscle_force/1"].values,
                                  data["muscle_force"][0, :, 1])
    np.testing.assert_array_equal(recording["scalars"]["gains/L/1_2"].values, data["gains"][:, 1, 2])


def test_batch_mean_and_points(recording, data):
    hand = data["hand_pos"]
    np.testing.assert_allclose(recording["scalars"]["mean/hand/y"].values, hand.mean(0)[:, 1])
    np.testing.assert_allclose(recording["scalars"]["mean/hand_sd/x"].values,
                               hand.std(0, ddof=1)[:, 0])
    pts = recording["components"][("trials/1/hand", "Points3D:positions")]
    assert pts.values.shape == (N, 1, 3)
    np.testing.assert_allclose(pts.values[:, 0], hand[1], atol=1e-6)  # stored as float32
    arrows = recording["components"][("trials/0/perturbation", "Arrows3D:vectors")]
    np.testing.assert_allclose(arrows.values[:, 0], 0.01 * data["perturbation"][0, :, 0], atol=1e-6)


def test_max_trials_and_shape_errors(data, tmp_path):
    path = log_trials(tmp_path / "two.rrd", t=data["t"], hand_pos=data["hand_pos"],
                      u=data["u"], max_trials=2)
    rec = read_recording(path)
    assert "trials/1/u/0" in rec["entity_paths"] and "trials/2/hand" not in rec["entity_paths"]
    # the mean still uses all three trials
    np.testing.assert_allclose(rec["scalars"]["mean/hand/x"].values,
                               data["hand_pos"].mean(0)[:, 0])
    with pytest.raises(ValueError):
        log_trials(tmp_path / "bad.rrd", t=data["t"], hand_pos=data["hand_pos"],
                   u=data["u"][:, :-5])
    assert not (tmp_path / "bad.rrd").exists()
