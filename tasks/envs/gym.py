"""Gymnasium adapter: every registered task as a ``gymnasium.Env``, for reinforcement learning.

    import gymnasium
    import mjofc.tasks.envs.gym  # registers mjofc/<task>-v0 for every task of the registry

    env = gymnasium.make("mjofc/arm_reach-v0", field_gain=10.0)   # the task's options as keywords
    obs, info = env.reset(seed=0)

(``gymnasium.make("mjofc.tasks.envs.gym:mjofc/arm_reach-v0")`` imports this module itself.)
The environment wraps the task's dm-control environment (:mod:`mjofc.tasks.envs.environment`)
unchanged: the action is the neural command u (m,), the observation a ``Dict`` of what the
controller really gets (``sensors``: the delayed noisy sensor readings, ``available``: 1 where a
reading reaches the controller now, ``target``: the targets seen, ``time`` in s), the reward minus
the instantaneous cost x'Q[t]x + u'Ru (the last step adds the terminal cost; an episode's
return is minus the realized cost). An episode is the task's fixed horizon (N-1 steps); time is
part of the observation, so its end is a termination, not a truncation.

``reset(seed=s)`` seeds the motor and sensor noise with ``numpy.random.default_rng(s)``, the
generator a dm-control episode of the task with ``seed=s`` draws from: the same actions give the
same episode in both.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from .registry import load, names

__all__ = ["OFCEnv", "register_all", "env_id"]

NAMESPACE = "mjofc"


def env_id(task: str) -> str:
    """The Gymnasium id of a registered task: ``mjofc/<task>-v0``."""
    return f"{NAMESPACE}/{task}-v0"


class OFCEnv(gymnasium.Env):
    """A registered mjofc task (``task``, built with ``**options``) as a Gymnasium environment;
    ``render_mode="rgb_array"`` renders the MuJoCo scene (needs an OpenGL backend, e.g. EGL)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, task: str = "arm_reach", render_mode: str | None = None, **options):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array'; got {render_mode!r}")
        self.task_name, self.render_mode = task, render_mode
        self.dm_env = load(task, **options)
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / self.dm_env.task.lqg.dt)))
        # the specs of tasks with target blocks need an episode begun; that first reset draws
        # sensor noise, so the generator is put back where it was
        rng = self.dm_env.task._rng
        state = rng.bit_generator.state
        self.dm_env.reset()
        rng.bit_generator.state = state
        spec = self.dm_env.observation_spec()
        bounds = {"available": (0.0, 1.0), "time": (0.0, np.inf)}
        self.observation_space = spaces.Dict({
            k: spaces.Box(*bounds.get(k, (-np.inf, np.inf)), shape=s.shape, dtype=np.float64) for k, s in spec.items()})
        a = self.dm_env.action_spec()
        self.action_space = spaces.Box(-np.inf, np.inf, shape=a.shape, dtype=np.float64)

    def _observation(self, ts) -> dict:
        # copies: the task may reuse its buffers from step to step
        return {k: np.array(v, dtype=np.float64, copy=True) for k, v in ts.observation.items()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:  # the noise of the coming episodes: the task's generator, reseeded
            self.dm_env.task._rng = np.random.default_rng(seed)
        return self._observation(self.dm_env.reset()), {}

    def step(self, action):
        ts = self.dm_env.step(np.asarray(action, dtype=np.float64))
        return self._observation(ts), float(ts.reward), bool(ts.last()), False, {}

    def render(self):
        if self.render_mode == "rgb_array":
            return self.dm_env.physics.render(height=240, width=320, camera_id=-1)
        return None


def register_all() -> list[str]:
    """Register ``mjofc/<task>-v0`` for every task of the registry (done on import); the ids."""
    ids = []
    for name in names():
        gid = env_id(name)
        if gid not in gymnasium.registry:
            gymnasium.register(id=gid, entry_point=f"{__name__}:OFCEnv", kwargs={"task": name})
        ids.append(gid)
    return ids


register_all()
