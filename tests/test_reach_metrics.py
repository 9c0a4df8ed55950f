"""Reach measures (tasks.analysis.reach_metrics) on paths of known geometry, and their place in
every run's metrics.json (run_task returns the trials with them)."""

import json

import numpy as np
import pytest

from mjofc.tasks.analysis.reach_metrics import end_covariance_axes, lateral_position, mean_se, reach_metrics
from mjofc.tasks.runs.task_run import TaskRun, run_task
from mjofc.tasks.sim.closed_loop import ClosedLoopResult

T = np.linspace(0.0, 0.5, 51)


def _reach(direction, bump, trials=4, noise=0.0, seed=0):
    """Straight reaches of 10 cm along ``direction`` (x, y) with a sideways bump ``bump`` (x, y)
    peaking mid-movement; positions and velocities (trials, time, 3)."""
    s = T / T[-1]
    along = 0.1 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    side = np.sin(np.pi * s) ** 2
    path = np.zeros((trials, len(T), 3))
    path[..., :2] = along[:, None] * np.asarray(direction, float) + side[:, None] * np.asarray(bump, float)
    path[:, :, :2] += noise * np.random.default_rng(seed).standard_normal((trials, 1, 2)) * s[:, None]
    return path, np.gradient(path, T, axis=1), path[0, -1]  # the target: where trial 0 ends


def test_lateral_is_positive_to_the_right_of_the_motion():
    path, vel, target = _reach((0, 1), (0.02, 0))  # moving +y, pushed to +x: the right
    m = reach_metrics("hand", T, path, vel, target)
    assert m["hand_lateral_peak_m"] == pytest.approx(0.02) and m["hand_lateral_peak_time_s"] == pytest.approx(0.25)
    assert m["hand_lateral_end_m"] == pytest.approx(0.0, abs=1e-15)
    path, vel, target = _reach((0, -1), (0.02, 0))  # moving -y, pushed to +x: the left
    assert reach_metrics("hand", T, path, vel, target)["hand_lateral_peak_m"] == pytest.approx(-0.02)
    path, vel, target = _reach((1, 0), (0, -0.01))  # moving +x, pushed to -y: the right
    assert lateral_position(path, target)[0].max() == pytest.approx(0.01)


def test_standard_errors_are_those_of_means_and_none_for_one_trial():
    x = np.array([1.0, 2.0, 4.0, 5.0])
    assert mean_se(x) == (3.0, pytest.approx(np.std(x, ddof=1) / 2))
    assert mean_se(x[:1]) == (1.0, None)
    path, vel, target = _reach((0, 1), (0.02, 0), trials=1)
    m = reach_metrics("hand", T, path, vel, target)
    assert m["hand_lateral_peak_m"] == pytest.approx(0.02)
    for key in ("hand_lateral_peak_m_se", "hand_lateral_end_m_se", "hand_end_error_per_trial_m_se",
                "hand_end_sd_m", "hand_end_cov_axes_m", "hand_end_sd_across_m", "hand_peak_speed_per_trial_m_s_se"):
        assert m[key] is None, key


def test_end_point_scatter_along_across_and_principal_axes():
    rng = np.random.default_rng(3)
    ends = np.zeros((4000, 3))
    ends[:, 0], ends[:, 1] = 0.002 * rng.standard_normal(4000), 0.1 + 0.006 * rng.standard_normal(4000)
    sd, axes = end_covariance_axes(ends)
    assert sd == pytest.approx([0.006, 0.002], rel=0.05) and abs(axes[0, 1]) == pytest.approx(1.0, abs=1e-3)
    path = np.zeros((4000, 2, 3))
    path[:, 1] = ends
    m = reach_metrics("hand", np.array([0.0, 0.5]), path, np.zeros_like(path), (0.0, 0.09, 0.0))  # 1 cm short
    assert m["hand_end_sd_along_m"] == pytest.approx(0.006, rel=0.05)   # along the motion (+y)
    assert m["hand_end_sd_across_m"] == pytest.approx(0.002, rel=0.05)
    assert abs(m["hand_end_cov_major_angle_deg"]) < 2.0                 # the major axis lies along the motion
    assert m["hand_end_error_mean_path_m"] == pytest.approx(0.01, abs=5e-4)
    assert m["hand_end_error_mean_path_m_se"] == pytest.approx(0.006 / np.sqrt(4000), rel=0.05)  # along the error


def test_a_vertical_movement_has_no_lateral_side():
    path = np.zeros((3, 5, 3))
    path[:, :, 2] = np.linspace(0, 0.2, 5)
    m = reach_metrics("tip", np.arange(5.0), path, np.gradient(path, axis=1), (0.0, 0.0, 0.2))
    assert lateral_position(path, (0, 0, 0.2)) is None
    assert m["tip_lateral_peak_m"] is None and m["tip_end_sd_across_m"] is None
    assert m["tip_end_error_mean_path_m"] == 0.0


def test_a_run_returns_its_trials_and_writes_the_metrics(tmp_path):
    """A curl field pushes a forward reach to the right (positive lateral peak), more than none."""
    out = tmp_path / "run"
    run = run_task("point_mass_reach", out, trials=6, seed=2, options={"field_gain": 10.0, "target": (0.0, 0.2)})
    assert isinstance(run, TaskRun) and isinstance(run.result, ClosedLoopResult) and run.out == out
    assert run.result.hand["hand"].shape[0] == 6 and run.env.task.policy is not None
    written = json.loads((out / "metrics.json").read_text())
    assert written["options"] == {"field_gain": 10.0, "target": [0.0, 0.2]}  # values, not strings
    assert written["hand_lateral_peak_m"] == run["hand_lateral_peak_m"] == run.metrics["hand_lateral_peak_m"]
    assert written["hand_lateral_peak_m"] > 0.02 and written["hand_lateral_peak_m_se"] > 0
    still = run_task("point_mass_reach", None, trials=6, seed=2, options={"target": (0.0, 0.2)})
    assert still.out is None and abs(still["hand_lateral_peak_m"]) < 0.2 * written["hand_lateral_peak_m"]
    one = run_task("point_mass_reach", tmp_path / "one", trials=1, seed=2)
    written = json.loads((tmp_path / "one" / "metrics.json").read_text())
    assert written["mean_cost_se"] is None and written["hand_lateral_peak_m_se"] is None and one["trials"] == 1
