"""Bad input to the MuJoCo closed loop: each case raises an error naming the problem (and no
silent NaN, no silently dropped perturbation, no command that MuJoCo would quietly zero)."""

from types import SimpleNamespace

import numpy as np
import pytest

from mjofc.models.naming import UnknownNameError
from mjofc.tasks.sim.closed_loop import SimulationDiverged, TargetJump, run_closed_loop
from mjofc.tasks.sim.perturbations import ConstantForce, VelocityField
from mjofc.tasks.experiments.reaching import point_mass_reach
from mjofc.tasks.sim.runtime import Gate


@pytest.fixture(scope="module")
def reach():
    return point_mass_reach(duration=0.3)


def run(reach, policy=None, n_trials=3, **kw):
    return run_closed_loop(reach.lqg, reach.model, reach.policy if policy is None else policy, n_trials,
                           np.random.default_rng(0), **kw)


def test_a_diverging_controller_is_stopped_before_mujoco_zeroes_its_commands(reach):
    # -50 L destabilizes the loop: the commands grow past 1e10 (MuJoCo would replace them by 0
    # and the trial would look finite), so the run stops and names the trial and step
    bad = SimpleNamespace(L=-50 * reach.policy.L, K=reach.policy.K)
    with pytest.raises(SimulationDiverged, match=r"controller diverged in trial \d+ at step \d+"):
        run(reach, bad)


@pytest.mark.parametrize("gain", ["L", "K"])
def test_non_finite_policy_gains_are_refused(reach, gain):
    G = {"L": reach.policy.L.copy(), "K": reach.policy.K.copy()}
    G[gain][3, 0, 0] = np.nan
    with pytest.raises(ValueError, match=f"policy gains {gain} contain non-finite"):
        run(reach, SimpleNamespace(**G))


@pytest.mark.parametrize("delta, match", [((np.nan, 0.0), "finite"), ((0.01, 0.0, 0.0), "2 finite number")])
def test_bad_jump_delta_is_refused(reach, delta, match):
    with pytest.raises(ValueError, match=match):
        run(reach, jumps=(TargetJump("target", 0.1, delta),))


@pytest.mark.parametrize("offset", [np.array([np.nan, 0.0]), np.zeros(3), np.zeros((2, 2))])
def test_bad_qpos_offset_is_refused(reach, offset):
    with pytest.raises(ValueError, match=r"qpos_offset must be finite with shape \(2,\) or \(3, 2\)"):
        run(reach, qpos_offset=offset)


def test_a_per_trial_qpos_offset_is_accepted(reach):
    res = run(reach, qpos_offset=np.zeros((3, 2)))
    assert np.isfinite(res.qpos).all()


@pytest.mark.parametrize("n, err, match", [(0, ValueError, "n_trials must be at least 1"),
                                           (-1, ValueError, "at least 1"),
                                           (2.7, TypeError, "n_trials must be an integer"),
                                           ("4", TypeError, "integer"), (True, TypeError, "integer")])
def test_bad_trial_counts_are_refused(reach, n, err, match):
    with pytest.raises(err, match=match):
        run(reach, n_trials=n)


def test_bad_step_count_is_refused(reach):
    with pytest.raises(ValueError, match="n_steps must be at least 2"):
        run(reach, n_steps=1)


@pytest.mark.parametrize("window, match", [((0,), r"\(start, end\)"), (("a", 1), r"\(start, end\)"),
                                           ((0.2, 0.1), "finite start before its end"),
                                           ((0.0, 5.0), "outside the trial")])
def test_bad_gate_windows_are_refused(reach, window, match):
    with pytest.raises(ValueError, match=match):
        run(reach, gates=(Gate("proprio", window),))


@pytest.mark.parametrize("window, match", [((0.3, 0.1), "finite start before its end"),
                                           ((5.0, 6.0), "starts outside the trial"),
                                           ((np.nan, 1.0), "finite start")])
def test_a_perturbation_that_would_never_act_is_refused(reach, window, match):
    with pytest.raises(ValueError, match=match):  # a bad window is refused when built, a late one by the run
        run(reach, perturbations=(VelocityField(body="mass", site="hand", matrix=np.eye(2), window=window),))


def test_an_open_ended_perturbation_window_is_accepted(reach):
    res = run(reach, perturbations=(ConstantForce(body="mass", site="hand", vector=(0.1, 0, 0), window=(0.1, np.inf)),))
    assert np.abs(res.perturbation["hand"]).max() > 0


def test_unknown_hand_site_is_named_as_a_site(reach):
    with pytest.raises(UnknownNameError, match="site 'nope'"):
        run(reach, hand_sites=("nope",))


# --- the MJCF plant must be the LQG model's, and the run must fit in memory ----------------
def test_a_mujoco_model_other_than_the_lqg_models_is_refused_naming_the_mismatch(reach):
    """Regression: the two_point_masses plant under point_mass_2d's LQG model ran without a word."""
    from mjofc import models

    with pytest.raises(ValueError, match=r"does not match the LQG model: sensor values 6 where the LQG model has "
                                         r"12; no sensor 'q_x'.*simulate the model the LQG model was built from"):
        run_closed_loop(reach.lqg, models.load("two_point_masses"), reach.policy, 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"time step 0.005 s where the LQG model has 0.01 s"):
        run_closed_loop(reach.lqg, models.load("point_mass_2d", timestep=0.005), reach.policy, 2,
                        np.random.default_rng(0))


def test_a_run_larger_than_the_memory_is_refused_before_allocating(reach, monkeypatch):
    from mjofc.controllers import errors
    from mjofc.controllers.linear_sim import simulate

    monkeypatch.setattr(errors, "available_memory", lambda: 10**9)
    with pytest.raises(errors.TooLarge, match=r"1000000 trials of 31 steps would need about .* of memory; 1 GB are "
                                             r"available; run fewer trials"):
        run(reach, n_trials=1_000_000)
    with pytest.raises(errors.TooLarge, match=r"1000000 trials of 31 steps on the linear model would need about"):
        simulate(reach.policy, 1_000_000, np.random.default_rng(0))


def test_a_diverged_batch_is_not_valid_and_a_normal_one_is(reach):
    """invalid_reason: a realized cost 10⁶ times the linear model's expected cost, or a hand faster
    than sound, mark a run as not valid; an ordinary batch of the same reach passes both."""
    from mjofc.tasks.sim.closed_loop import MAX_HAND_SPEED, VALID_COST_FACTOR, invalid_reason

    res = run(reach, n_trials=4)
    expected = float(res.cost.mean())
    assert invalid_reason(res, expected) is None
    assert invalid_reason(res, 2 * expected / VALID_COST_FACTOR) is None  # half the limit
    assert "times the linear model's expected cost" in invalid_reason(res, 0.5 * expected / VALID_COST_FACTOR)
    res.hand_vel["hand"][1, 7, 0] = 1.01 * MAX_HAND_SPEED
    assert "(trial 1, step 7; above 343 m/s)" in invalid_reason(res, expected)
