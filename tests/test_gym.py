"""Gymnasium adapter: every task registered as mjofc/<task>-v0, gymnasium's env checker, and an
episode through gymnasium equal to the dm-control episode with the same seed."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from dm_env import StepType, TimeStep  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import mjofc.tasks as tasks  # noqa: E402
import mjofc.tasks.envs.gym as mjgym  # noqa: E402
from mjofc.tasks.envs.environment import LQGAgent, run_episode  # noqa: E402

CHECKED = ["point_mass_reach", "arm_reach"] + (["reach"] if "reach" in tasks.names() else [])
# the only warnings allowed: the command and the readings have no natural bounds (Box of ±inf)
UNBOUNDED = ("infinity", "symmetric and normalized")


def test_every_task_is_registered():
    for name in tasks.names():
        assert mjgym.env_id(name) in gymnasium.registry
    assert mjgym.register_all() == [mjgym.env_id(n) for n in tasks.names()]  # again: no double registration


@pytest.mark.parametrize("task", CHECKED)
def test_env_checker_passes(task):
    env = gymnasium.make(mjgym.env_id(task))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    other = [str(w.message) for w in caught if not any(s in str(w.message) for s in UNBOUNDED)]
    assert not other, other
    env.close()


def test_options_reach_the_task():
    env = gymnasium.make("mjofc/point_mass_reach-v0", target=(0.05, 0.15), duration=0.3)
    obs, _ = env.reset(seed=0)
    assert np.allclose(obs["target"], [0.05, 0.15]) and obs["time"][0] == 0.0
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, _ = env.step(np.zeros(2))
        steps += 1
    assert terminated and not truncated and steps == env.unwrapped.dm_env.task.N - 1
    with pytest.raises(ValueError, match="unknown option"):
        gymnasium.make("mjofc/point_mass_reach-v0", field_gian=3.0)


def _as_timestep(obs, first: bool) -> TimeStep:
    return TimeStep(StepType.FIRST if first else StepType.MID, None, None, obs)


def test_episode_equals_the_dm_control_episode_with_the_same_seed():
    """reset(seed=s) seeds the noise as the task's seed=s does: the OFC policy driven through
    gymnasium gives the dm-control episode's observations, actions and return."""
    seed = 11
    dm_env = tasks.load("point_mass_reach", field_gain=5.0, seed=seed)
    steps, actions = run_episode(dm_env, LQGAgent.for_environment(dm_env))
    env = gymnasium.make("mjofc/point_mass_reach-v0", field_gain=5.0)
    agent = LQGAgent.for_environment(env.unwrapped.dm_env)
    obs, _ = env.reset(seed=seed)
    gym_actions, rewards, done, k = [], [], False, 0
    while not done:
        np.testing.assert_array_equal(obs["sensors"], steps[k].observation["sensors"])
        action = agent.step(_as_timestep(obs, k == 0))
        gym_actions.append(action)
        obs, reward, terminated, truncated, _ = env.step(action)
        rewards.append(reward)
        done, k = terminated or truncated, k + 1
    np.testing.assert_array_equal(np.array(gym_actions), np.array(actions))
    assert sum(rewards) == sum(ts.reward for ts in steps[1:])
