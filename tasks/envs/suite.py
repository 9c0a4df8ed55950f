"""dm-control task environments, declared suite-style (a few lines each, registered by name).

A task's physics is the MJCF plant (:class:`Physics` adds named quantities), its task object an
:class:`OFCTask` (a ``dm_control.suite.base.Task``), wrapped in ``control.Environment``:

* the **action** is the neural command u (m,);
* the **observation** is what the controller really gets: ``sensors`` — the delayed, noisy
  output of the task's sensor models (the same :class:`~mjofc.tasks.sim.runtime.Sensorimotor` as the
  batched closed loop), ``available`` — 1 for sensed values that reach the controller now, 0
  for gated ones, ``target`` — the targets the subject sees, and ``time`` (s);
* the **reward** is minus the instantaneous cost x'Q[t]x + u'Ru of the task (the last step adds
  the terminal cost), so an episode's return is minus the realized cost;
* perturbations (force fields, pulses) are applied in ``before_step`` through ``xfrc_applied``.

An OFC policy is an agent (:class:`LQGAgent`): it keeps its own estimate and maps each
``TimeStep`` to an action, so any dm_env loop can run it. With the same seed an episode equals
the batched closed loop's trial (same random draws in the same order).
"""

from __future__ import annotations

import collections
import numbers

from ..outputs.render import headless_default

headless_default()  # before dm_control is imported: no GLFW attempt on a machine without a display

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from dm_control import mujoco as dm_mujoco  # noqa: E402
from dm_control.mujoco.wrapper import core as dm_core  # noqa: E402
from dm_control.rl import control  # noqa: E402
from dm_control.suite import base  # noqa: E402
from dm_env import specs  # noqa: E402

from ...controllers._checks import real_number  # noqa: E402
from ..experiments import reaching
from ..sim.perturbations import VelocityField, curl_field, lateral_field
from .registry import register
from ..sim.runtime import Estimator, Gate, PlantArrays, Sensorimotor, TargetJump, check_gates, gate_mask, lqg_state

__all__ = ["Physics", "OFCTask", "LQGAgent", "make_environment", "run_episode"]


class Physics(dm_mujoco.Physics):
    """Named physical quantities, so task code never indexes raw arrays."""

    def hand_position(self, site: str = "hand") -> np.ndarray:
        return self.named.data.site_xpos[site].copy()

    def hand_velocity(self, site: str = "hand") -> np.ndarray:
        return self.named.data.sensordata[f"{site}_vel"].copy()

    def joint_angles(self) -> np.ndarray:
        return self.data.qpos.copy()


class OFCTask(base.Task):
    """A movement task for an OFC controller: the LQG model and cost of ``reach`` (a
    :class:`~mjofc.tasks.experiments.reaching.Reach`), with perturbations, sensory gates and target jumps."""

    def __init__(self, reach, *, perturbations=(), gates=(), jumps=(), seed=None):
        super().__init__(random=None)
        self.reach, self.lqg, self.policy = reach, reach.lqg, reach.policy
        self.N = reach.policy.N
        self.perturbations, self.gates, self.jumps = tuple(perturbations), tuple(gates), tuple(jumps)
        duration = (self.N - 1) * self.lqg.dt
        check_gates(self.lqg, self.gates, duration)
        for jp in self.jumps:  # the batched closed loop's rules (run_closed_loop), so both agree
            if jp.target not in self.lqg.target_names:
                raise ValueError(f"unknown target block {jp.target!r} in jump; target blocks: "
                                 f"{', '.join(self.lqg.target_names) or 'none'}")
            t = jp.time
            if isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real) or not 0 <= t < duration:
                raise ValueError(f"target jump time must be a number of seconds inside the trial (0 to "
                                 f"{duration:g} s, the end excluded); got {t!r}")
            blk = self.lqg.blocks[jp.target]
            size = blk.stop - blk.start
            try:
                delta = np.atleast_1d(np.asarray(jp.delta, float))
            except (TypeError, ValueError):
                delta = None
            if delta is None or delta.shape not in ((1,), (size,)) or not np.isfinite(delta).all():
                raise ValueError(f"jump of {jp.target!r}: delta must be {size} finite number(s) (the size of "
                                 f"the target block, or one for all); got {jp.delta!r}")
        try:
            self._rng = np.random.default_rng(seed)
        except (TypeError, ValueError):
            raise ValueError(f"seed must be None or an integer >= 0; got {seed!r}") from None
        self.Q, self.R = reach.policy.problem.Q, reach.policy.problem.R

    # --- episode -------------------------------------------------------------------------
    def initialize_episode(self, physics):
        lin = self.lqg.lin
        physics.data.qpos[:], physics.data.qvel[:], physics.data.act[:] = lin.qpos0, lin.qvel0, lin.act0
        physics.data.ctrl[:] = lin.ctrl0
        mujoco.mj_forward(physics.model.ptr, physics.data.ptr)
        self.body = Sensorimotor(self.lqg, physics.model.ptr, 1, perturbations=self.perturbations)
        self.body.start(PlantArrays.of_data(physics.data.ptr))
        x1 = self.policy.problem.x1
        self.goal = {name: x1[self.lqg.blocks[name]][None].copy() for name in self.lqg.target_names}
        self.t = 0
        super().initialize_episode(physics)

    def _state(self, physics) -> np.ndarray:
        d = physics.data
        z = {sm.name: zi for sm, zi in zip(self.lqg.sensor_models, self.body.z)}
        return lqg_state(self.lqg, d.qpos[None], d.qvel[None], d.act[None], self.body.g, z, self.goal)[0]

    # --- specs ---------------------------------------------------------------------------
    def action_spec(self, physics):
        return specs.Array(shape=(self.lqg.m,), dtype=np.float64, name="u")

    def observation_spec(self, physics):
        p, k = self.lqg.p, len(self._target_values())
        return collections.OrderedDict(
            sensors=specs.Array((p,), np.float64, "sensors"),
            available=specs.Array((p,), np.float64, "available"),
            target=specs.Array((k,), np.float64, "target"),
            time=specs.Array((1,), np.float64, "time"))

    def _target_values(self) -> np.ndarray:
        if self.lqg.target_names:
            return np.concatenate([self.goal[n][0] for n in self.lqg.target_names])
        return np.asarray(self.reach.target, float).ravel()

    # --- step ----------------------------------------------------------------------------
    def get_observation(self, physics):
        time = self.t * self.lqg.dt
        for jp in self.jumps:
            if int(round(jp.time / self.lqg.dt)) == self.t and (jp.trials is None or np.asarray(jp.trials)[0]):
                self.goal[jp.target] = self.goal[jp.target] + np.asarray(jp.delta, float)
        mujoco.mj_forward(physics.model.ptr, physics.data.ptr)  # acceleration-stage sensors current
        self._x = self._state(physics)
        y = self.body.sense(self._rng)[0]
        mask = gate_mask(self.lqg, self.gates, time)
        available = np.ones(self.lqg.p) if mask is None else mask.astype(float)
        return collections.OrderedDict(sensors=y, available=available, target=self._target_values().copy(),
                                       time=np.array([time]))

    def before_step(self, action, physics):
        u = np.asarray(action, float).reshape(1, self.lqg.m)
        if not np.all(np.isfinite(u)):
            raise ValueError(f"action must be finite; got {action!r}")
        x = self._x
        self._reward = -float(x @ self.Q[self.t] @ x + u[0] @ self.R @ u[0])
        self.body.act(u, self._rng, self.t * self.lqg.dt)
        self.t += 1

    def get_reward(self, physics):
        r = self._reward
        if self.t == self.N - 1:  # the terminal cost, on the state after the last step
            x = self._state(physics)
            r -= float(x @ self.Q[self.N - 1] @ x)
        return r

    def get_termination(self, physics):
        return 1.0 if self.t >= self.N - 1 else None


class LQGAgent:
    """An OFC policy as a dm_env agent: ``step(timestep) -> action`` with its own estimate."""

    def __init__(self, lqg, policy):
        self.lqg, self.policy = lqg, policy
        self.est = Estimator(lqg, policy, 1)
        self.t = 0

    @classmethod
    def for_environment(cls, env) -> "LQGAgent":
        return cls(env.task.lqg, env.task.policy)

    def step(self, timestep) -> np.ndarray:
        obs = timestep.observation
        if timestep.first():
            self.est.reset()
            self.t = 0
        if self.lqg.target_names:  # the seen target: follow it in the estimate
            seen, i = obs["target"], 0
            for name in self.lqg.target_names:
                blk = self.lqg.blocks[name]
                k = blk.stop - blk.start
                delta = seen[i:i + k] - self.est.xhat[0, blk]
                if np.any(delta != 0):
                    self.est.move_target(name, delta)
                i += k
        y = np.asarray(obs["sensors"], float)[None]
        u = self.est.control(self.t)
        self.est.update(u, y, self.t, np.asarray(obs["available"]) > 0.5)
        self.t += 1
        return u[0]


def make_environment(reach, **task_options) -> control.Environment:
    """A ``control.Environment`` over the plant of ``reach`` (episode: the policy's N-1 steps)."""
    physics = Physics.from_model(dm_core.MjModel(reach.model))  # wraps the same MjModel
    return control.Environment(physics, OFCTask(reach, **task_options))


def run_episode(env, agent):
    """Run one episode; returns (timesteps, actions) lists."""
    ts = env.reset()
    steps, actions = [ts], []
    while not ts.last():
        a = agent.step(ts)
        actions.append(a)
        ts = env.step(a)
        steps.append(ts)
    return steps, actions


# --- option helpers: each refuses a bad option value with its name and what it should be -----
FIELDS = ("curl", "left", "right")




def _field(body: str, site: str, kind: str, gain: float):
    if not isinstance(kind, str) or kind not in FIELDS:  # also with gain 0: a typo is not silently ignored
        raise ValueError(f"field must be 'curl', 'left' or 'right'; got {kind!r}")
    real_number("field_gain", gain)
    if not gain:
        return ()
    if kind == "curl":
        return (VelocityField(body=body, site=site, matrix=curl_field(gain)),)
    if kind in ("left", "right"):
        return (VelocityField(body=body, site=site, matrix=lateral_field(abs(gain), 1 if kind == "right" else -1)),)
    raise ValueError(f"field must be 'curl', 'left' or 'right'; got {kind!r}")


def _gates(gate):
    if gate is None:
        return ()
    if not isinstance(gate, (tuple, list)) or len(gate) != 3 or not isinstance(gate[0], str):
        hint = " (quote the modality name)" if isinstance(gate, str) and gate.startswith("(") else ""
        raise ValueError(f"gate must be (modality, start s, end s), e.g. ('proprio', 0.1, 0.3); "
                         f"got {gate!r}{hint}")
    modality, start, end = gate
    return (Gate(modality, (real_number("gate start", start), real_number("gate end", end))),)


def _jumps(jump, block="target"):
    if jump is None:
        return ()
    if not isinstance(jump, (tuple, list)) or len(jump) != 2:
        raise ValueError(f"jump must be (time s, delta), e.g. (0.2, (0.05, 0.0)); got {jump!r}")
    time, delta = jump
    try:
        delta = tuple(float(v) for v in np.atleast_1d(np.asarray(delta, float)))
    except (TypeError, ValueError):
        raise ValueError(f"jump delta must be finite numbers (m or rad); got {jump[1]!r}") from None
    return (TargetJump(block, real_number("jump time", time), delta),)


# --- the tasks -------------------------------------------------------------------------------
@register("point_mass_reach", tags=("reach", "todorov2002"))
def point_mass_reach(target=(0.0, 0.2), duration=0.5, motor_noise=0.4, sensor_noise=0.4, field="curl",
                     field_gain=0.0, gate=None, seed=None):
    """2-D point mass reaching a target (T&J 2002 parameters)."""
    real_number("sensor_noise", sensor_noise, minimum=0)
    perturbations, gates = _field("mass", "hand", field, field_gain), _gates(gate)
    reach = reaching.point_mass_reach(target, duration, motor_noise=motor_noise, sensor_scale=sensor_noise)
    return make_environment(reach, perturbations=perturbations, gates=gates, seed=seed)


@register("target_jump_reach", tags=("reach", "li2018"))
def target_jump_reach(target=(0.0, 0.2), jump=(0.2, (0.05, 0.0)), duration=0.5, motor_noise=0.4,
                      sensor_noise=0.4, gate=None, seed=None):
    """2-D point mass whose target jumps ``jump = (time s, (dx, dy) m)`` during the reach."""
    real_number("sensor_noise", sensor_noise, minimum=0)
    jumps, gates = _jumps(jump), _gates(gate)
    reach = reaching.point_mass_reach(target, duration, motor_noise=motor_noise, sensor_scale=sensor_noise)
    return make_environment(reach, jumps=jumps, gates=gates, seed=seed)


@register("single_joint_reach", tags=("reach", "li2018"))
def single_joint_reach(target_angle=0.5, duration=0.6, motor_noise=0.2, jump=None, gate=None, seed=None):
    """Li et al. 2018's single-joint arm rotating to a target angle (Δt = 1 ms)."""
    jumps, gates = _jumps(jump), _gates(gate)
    reach = reaching.single_joint_reach(target_angle, duration, motor_noise=motor_noise)
    return make_environment(reach, jumps=jumps, gates=gates, seed=seed)


@register("arm_reach", tags=("reach",))
def arm_reach(direction=(0.0, 1.0), distance=0.1, duration=0.6, motor_noise=0.2, field="curl", field_gain=0.0,
              gate=None, relinearize=2, seed=None):
    """Two-link arm, 10-cm point-to-point reach; field='curl', 'left' or 'right' on the hand.
    ``relinearize``: passes of linearization along the mean path (iterative LQG; 0: start posture)."""
    perturbations, gates = _field("forearm", "hand", field, field_gain), _gates(gate)
    reach = reaching.arm_reach(direction, distance, duration, motor_noise=motor_noise, relinearize=relinearize)
    return make_environment(reach, perturbations=perturbations, gates=gates, seed=seed)


@register("bimanual_reach", tags=("reach", "diedrichsen2007"))
def bimanual_reach(cursors=2, field="right", field_gain=0.0, stiffness=0.0, seed=None):
    """Diedrichsen 2007 on the MuJoCo pair: both hands reach 10 cm in 900 ms, cursors=1 or 2.
    One cursor (the hands' mean) or two; a lateral field on the left hand, field='right' or
    'left' (F_x = ±field_gain·v_y), and a spring of ``stiffness`` there (the plant only)."""
    from ..experiments import bimanual

    if cursors not in (1, 2):
        raise ValueError(f"cursors must be 1 or 2; got {cursors!r}")
    if field not in ("left", "right"):
        raise ValueError(f"field must be 'left' or 'right'; got {field!r}")
    gain = abs(real_number("field_gain", field_gain)) * (1 if field == "right" else -1)
    exp = bimanual.build("one" if cursors == 1 else "two")
    starts = np.concatenate([exp.start["left_hand"][:2], exp.start["right_hand"][:2]])
    goals = np.concatenate([exp.goal["left_hand"][:2], exp.goal["right_hand"][:2]])
    reach = reaching.Reach(exp.model, exp.lqg, exp.policy, starts, goals, exp.q_goal, exp.world_targets())
    return make_environment(reach, perturbations=bimanual.plant_perturbations(exp, gain, stiffness), seed=seed)


@register("telescopic_targets", tags=("todorov2002",))
def telescopic_targets(M=3, seed=None):
    """Telescopic pole (M masses) passing four end-effector targets (T&J 2002 Sim 7)."""
    return make_environment(reaching.pole_targets(M), seed=seed)
