"""dm-control environments: dm_env conformance for every registered task, the registry, and the
environment-versus-batched-closed-loop identity."""

import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils

import mjofc.tasks as tasks
from mjofc.tasks.sim.closed_loop import run_closed_loop
from mjofc.tasks.envs.suite import LQGAgent, run_episode

ALL = tasks.names()


def test_registry_lists_the_issue_tasks():
    assert {"point_mass_reach", "single_joint_reach", "arm_reach", "bimanual_reach",
            "telescopic_targets", "target_jump_reach"} <= set(ALL)
    assert "bimanual_reach" in tasks.names("diedrichsen2007")


def test_unknown_task_and_option_say_what_exists():
    with pytest.raises(ValueError, match="unknown task 'reach'; known: arm_reach"):
        tasks.load("reach")
    with pytest.raises(ValueError, match="unknown option .*its options: target"):
        tasks.load("point_mass_reach", tagret=(0, 0.1))
    with pytest.raises(ValueError, match="unknown modality 'vision'"):
        tasks.load("point_mass_reach", gate=("vision", 0.0, 0.1))


def _conformance_case(name):
    class Conformance(test_utils.EnvironmentTestMixin, absltest.TestCase):
        def make_object_under_test(self):
            return tasks.load(name, seed=0)

        def make_action_sequence(self):
            # zero commands for a whole episode and into the next: the LAST → FIRST contract
            env = self.environment
            for _ in range(env.task.N + 3):
                yield np.zeros(env.action_spec().shape)

    Conformance.__name__ = f"Conformance_{name}"
    return Conformance


for _name in ALL:
    globals()[f"TestConformance_{_name}"] = _conformance_case(_name)


@pytest.mark.parametrize("name, options", [
    ("point_mass_reach", dict(field_gain=5.0, seed=3)),
    ("target_jump_reach", dict(seed=4)),
    ("arm_reach", dict(field_gain=13.0, seed=1)),
    ("bimanual_reach", dict(cursors=1, field_gain=10.0, seed=2)),
    ("point_mass_reach", dict(gate=("proprio", 0.1, 0.3), seed=5)),
])
def test_episode_equals_the_batched_closed_loop(name, options):
    """Same seed, same numbers: the agent in the environment and a batch of one trial."""
    env = tasks.load(name, **options)
    steps, actions = run_episode(env, LQGAgent.for_environment(env))
    task = env.task
    res = run_closed_loop(task.lqg, task.reach.model, task.policy, 1, np.random.default_rng(options["seed"]),
                          perturbations=task.perturbations, gates=task.gates, jumps=task.jumps)
    assert len(actions) == task.N - 1
    assert np.allclose(np.array(actions), res.u[0], rtol=0, atol=1e-12)
    sensed = np.array([s.observation["sensors"] for s in steps[:-1]])
    assert np.allclose(sensed, res.y[0], atol=1e-12)
    # the return is minus the realized cost of the trial
    assert sum(s.reward for s in steps[1:]) == pytest.approx(-res.cost[0], rel=1e-10)


def test_target_jump_shows_in_the_observation():
    env = tasks.load("target_jump_reach", jump=(0.2, (0.05, 0.0)), seed=0)
    steps, _ = run_episode(env, LQGAgent.for_environment(env))
    seen = np.array([s.observation["target"] for s in steps])
    assert np.allclose(seen[19], [0.0, 0.2]) and np.allclose(seen[20], [0.05, 0.2])


def test_gating_shows_in_the_observation():
    env = tasks.load("point_mass_reach", gate=("proprio", 0.1, 0.3), seed=0)
    ts = env.reset()
    avail = [ts.observation["available"].min()]
    while not ts.last():
        ts = env.step(np.zeros(2))
        avail.append(ts.observation["available"].min())
    assert avail[:10] == [1.0] * 10 and avail[10:30] == [0.0] * 20 and avail[30] == 1.0
