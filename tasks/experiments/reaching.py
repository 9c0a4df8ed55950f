"""Point-to-point reaching with the MJCF two-link arm: model, LQG model and policy in one call.

The arm is linearized at its start posture (``mjd_transitionFD``) and then, by default, twice
along the policy's mean path (``relinearize=2``, iterative LQG: a time-varying A[t]); a forward
reach changes the elbow by 0.5 rad, and the start-posture model alone ends it 6.6 mm off the
target on MuJoCo (0.02 mm after relinearizing; 200 trials, s.e. 0.14 mm). "The hand ends on the target"
is stated in joint coordinates, at the posture that puts the hand exactly on the target
(:func:`mjofc.models.linearize.site_ik`): a first-order hand map p0 + J δq would miss a 10-cm
target by about a centimetre. Defaults (chosen here, documented for the tests and benchmark):
proprioception of joint angles, velocities and muscle torques with a sensory latency of 30 ms
in all (the estimator's own step plus a hard delay), readings of s.d. [0.005 rad, 0.05 rad/s,
0.5 N·m] at 10-ms intervals; Todorov & Jordan's second-order muscle (an extra 40-ms stage with
the exact hold before MuJoCo's own 40-ms first-order actuator, ``second_order_muscle``); signal-dependent motor
noise of density 0.02 √s per joint (20 % of the command per 10-ms step); position and velocity
held for the last 100 ms at 1e5 per s; effort 1e-3 (N·m)⁻² s⁻¹. The estimator is designed with
a small process noise on the joint velocities (0.1 rad/s per √s, 0.01 rad/s per 10-ms step)
that stands for unmodelled dynamics (the linearization, force fields); a larger one makes it
follow the senses more and its forward model less (under a curl field the hand then ends
nearer the target), at the price below.

Units: every noise and weight is physical and converted at the plant's Δt by
:mod:`mjofc.models.units`, so ``timestep`` changes the discretization, not the model; at the
10-ms step (:data:`~mjofc.models.units.DT_REF`) every matrix is the per-step one of the values
above. Delays are whole steps: a latency must be a multiple of Δt. One limit is not a unit: at
a design noise of 2 rad/s per √s the estimator's bandwidth on the joint velocities
(≈ 2/(0.05·√0.01) = 400 s⁻¹) is beyond what a 10-ms or 5-ms step resolves, so the filter passes
each velocity reading nearly whole into the command and the signal-dependent motor noise on it
grows as Δt shrinks (``arm_reach``'s realized cost in its linear model 14.4, 15.3, 16.2 at 10,
5, 2.5 ms); the default 0.1 rad/s per √s gives the same cost at 10 and 5 ms (``tests/test_units.py``).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import mujoco
import numpy as np

from ... import models
from ...controllers._checks import real_number
from ...controllers.lqg import FiniteHorizonPolicy, mean_commands, solve_finite_horizon
from ...models.linearize import linearize, site_ik
from ...models.lqg_model import LQGModel, along_path, assemble
from ...models import telescopic_pole, units
from ...models.sensors import MotorNoise, MuscleStage, SensorModel

__all__ = ["Reach", "arm_reach", "mean_commands", "lateral_direction", "point_mass_reach", "single_joint_reach",
           "pole_targets"]

PM_EFFORT = 1e-2 / 51  # N⁻² s⁻¹: T&J's R = r/N (r = 1e-4, N = 51 steps of 10 ms) as a rate, 1e-4/51 per 10-ms step
SENSORS = ("q_shoulder", "q_elbow", "dq_shoulder", "dq_elbow", "force_shoulder", "force_elbow")
SENSOR_SD = 0.5 * np.array([0.01, 0.01, 0.1, 0.1, 1.0, 1.0])  # per reading at units.DT_REF (10 ms)


@dataclass(frozen=True, eq=False)
class Reach:
    model: mujoco.MjModel
    lqg: LQGModel
    policy: FiniteHorizonPolicy
    start: np.ndarray      # hand position at the start (x, y), m
    target: np.ndarray     # (x, y), m
    q_target: np.ndarray   # joint posture with the hand on the target, rad
    world_targets: np.ndarray = None  # (n_targets, 3) target points in the world, for drawing


# --- argument checks: a bad value is named with what was expected, before anything is built --
def _steps(name: str, value, what: str = "time steps") -> int:
    """``value`` as a count (of ``what``): an integer >= 0 (not a bool), else a ValueError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name} must be an integer >= 0 ({what}); got {value!r}")
    return int(value)


def _vector(name: str, value, size: int, what: str) -> np.ndarray:
    """``value`` as ``size`` finite numbers, else a ValueError naming ``name`` and ``what``."""
    try:
        v = np.asarray(value, float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (size,) or not np.isfinite(v).all():
        raise ValueError(f"{name} must be {what}: {size} finite number(s); got {value!r}")
    return v


def _n_points(duration: float, dt: float) -> int:
    """Time points N of a movement of ``duration`` s at time step ``dt`` (at least 2)."""
    N = int(round(duration / dt)) + 1
    if N < 2:
        raise ValueError(f"duration must be at least one time step of the model (dt = {dt:g} s); "
                         f"got {duration!r}")
    return N


def _delay_steps(latency: float, dt: float, delay_steps) -> int:
    """The hard delay (steps) of a sensor whose total latency is ``latency`` s: the predictor-form
    estimator uses a reading one step after it arrives, so the hard delay is latency/Δt − 1.
    ``delay_steps`` (an integer) overrides ``latency``."""
    if delay_steps is not None:
        return _steps("delay_steps", delay_steps)
    real_number("delay", latency, positive=True, unit="s")
    k = units.delay_steps(latency, dt)
    if k < 1:
        raise ValueError(f"delay (the total sensory latency) must be at least one time step of the "
                         f"model (dt = {dt:g} s); got {latency!r} s")
    return k - 1


def _xy0(p) -> np.ndarray:
    p = np.atleast_2d(np.asarray(p, float))
    return np.hstack([p, np.zeros((len(p), 3 - p.shape[1]))])


def lateral_direction(model: mujoco.MjModel, keyframe: str = "start") -> np.ndarray:
    """Unit vector perpendicular to the shoulder–hand line at the keyframe (a reach that
    mostly rotates the shoulder; the elbow angle, hence the arm's inertia, barely changes)."""
    lin = linearize(model, keyframe)
    p0 = lin.s0[models.sensor_slice(model, "hand_pos")][:2]
    d = np.array([p0[1], -p0[0]])
    return d / np.linalg.norm(d)


def arm_reach(direction=(0.0, 1.0), distance: float = 0.10, duration: float = 0.6, *,
              delay: float = 0.03, delay_steps: int | None = None, second_order_muscle: bool = True,
              motor_noise: float = 0.02, sensor_scale: float = 1.0, hold: float = 0.1,
              position_weight: float = 1e5, velocity_weight: float = 0.2, effort: float = 1e-3,
              model_noise: float = 0.1, relinearize: int = 2, timestep: float | None = None) -> Reach:
    """Build and solve a reach of ``distance`` m along ``direction`` in ``duration`` s.

    Units (each converted at the plant's Δt by :mod:`mjofc.models.units`): ``delay`` s, the total
    sensory latency (hard delay latency/Δt − 1 steps; ``delay_steps`` sets the hard delay in steps
    instead); ``motor_noise`` √s, the density of the signal-dependent motor noise (s.d. per step
    motor_noise/√Δt, as a fraction of the command); ``sensor_scale``, a multiple of the readings'
    s.d. :data:`SENSOR_SD` at 10-ms intervals (per reading at Δt: ×√(10 ms/Δt)); ``hold`` s;
    ``position_weight`` s⁻¹, the weight per second of the squared joint-angle error (and of the
    velocities times ``velocity_weight`` s) over the hold; ``effort`` (N·m)⁻² s⁻¹ on ∫|u|² dt;
    ``model_noise`` rad/s per √s, the design process noise on the joint velocities (s.d.
    model_noise·√Δt per step; the estimator only): at the default 0.1 its velocity filter's
    bandwidth is one that 10-ms and 5-ms steps resolve (at 2 rad/s per √s, ≈ 400 s⁻¹, they do
    not, and the realized cost then grows as Δt shrinks: ``tests/test_units.py``); with the
    default passes of relinearization it gives the same mean end point as 2 rad/s per √s and a
    smaller spread and cost (400 MuJoCo trials of the forward reach, seed 0: end s.d. (1.82, 0.68)
    vs (3.08, 2.53) mm, mean end error 0.06 vs 0.14 mm, s.e. 0.10 and 0.20; cost 0.63 vs 14.3);
    ``timestep`` s, the plant's step (None: the MJCF's 10 ms).

    ``second_order_muscle``: the muscle is Todorov & Jordan 2002's second-order low-pass filter,
    an extra 40-ms stage (:class:`~mjofc.models.sensors.MuscleStage`, the exact zero-order hold
    into MuJoCo) before the arm's own 40-ms ``filterexact`` actuator. False leaves the first-order
    MuJoCo stage alone, whose force MuJoCo's step takes from the activation at the step's start
    (a half-step lag): its noise-free mean hand path then differs by 1.38 mm at 10 vs 5 ms
    (0.39 mm with the second stage; ``tests/test_units.py``).

    ``relinearize``: passes of iterative LQG (:func:`~mjofc.models.lqg_model.along_path`): the
    arm is re-linearized along the policy's noise-free mean path and the time-varying model
    solved again, that many times (0: the start-posture linearization only). Reaches that
    change the elbow angle (forward reaches) need it; 2–3 passes converge."""
    d = _vector("direction", direction, 2, "a non-zero (x, y) vector")
    if not np.linalg.norm(d) > 0:
        raise ValueError(f"direction must be a non-zero (x, y) vector; got {direction!r}")
    real_number("distance", distance, minimum=0, unit="m")
    real_number("duration", duration, positive=True, unit="s")
    real_number("motor_noise", motor_noise, minimum=0, unit="√s, a fraction of the command")
    real_number("sensor_scale", sensor_scale, minimum=0, unit="a multiple of the sensor s.d.")
    real_number("hold", hold, positive=True, unit="s")
    real_number("position_weight", position_weight, minimum=0, unit="per s")
    real_number("velocity_weight", velocity_weight, minimum=0, unit="s")
    real_number("effort", effort, positive=True, unit="(N·m)⁻² per s")
    real_number("model_noise", model_noise, minimum=0, unit="rad/s per √s")
    _steps("relinearize", relinearize, "passes of linearization along the mean path")
    model = models.load("two_link_arm", timestep=timestep)
    lin = linearize(model, "start")
    dt = lin.dt
    N, hold_steps = _n_points(duration, dt), units.hold_steps(hold, dt)
    d_steps = _delay_steps(delay, dt, delay_steps)
    d = d / np.linalg.norm(d)
    start = lin.s0[models.sensor_slice(model, "hand_pos")][:2]
    target = start + distance * d
    q_target = site_ik(model, "hand", target, lin.qpos0)
    sensors = SensorModel(SENSORS, units.reading_sd(sensor_scale, dt) * SENSOR_SD, delay_steps=d_steps,
                          name="proprio")
    lqg = assemble(model, lin, sensors, muscle=MuscleStage(0.04, hold="exact") if second_order_muscle else None,
                   motor_noise=MotorNoise(units.sd_per_step(motor_noise, dt)))
    E = np.vstack([lqg.error("q_shoulder", q_target[0]), lqg.error("q_elbow", q_target[1]),
                   velocity_weight * lqg.quantity("dq_shoulder"), velocity_weight * lqg.quantity("dq_elbow")])
    Q = np.zeros((N, lqg.n, lqg.n))
    Q[-hold_steps:] = units.weight_per_step(position_weight, dt) * E.T @ E
    W = np.zeros((lqg.n, lqg.n))
    W[lqg.blocks["qvel"], lqg.blocks["qvel"]] = units.increment_sd(model_noise, dt) ** 2 * np.eye(2)
    R = units.weight_per_step(effort, dt) * np.eye(2)
    policy = _solve(lqg, Q, R, process_cov=W)
    for _ in range(relinearize):
        lqg = along_path(lqg, model, policy.x_mean, mean_commands(policy))
        policy = _solve(lqg, Q, R, process_cov=W)
    return Reach(model, lqg, policy, start, target, q_target, _xy0(target))



def point_mass_reach(target=(0.0, 0.2), duration: float = 0.5, *, damping: float = 0.0,
                     delay: float = 0.05, delay_steps: int | None = None, motor_noise: float = 0.04,
                     sensor_scale: float = 0.4, hold: float = 0.05, hold_weight: float = 100.0,
                     effort: float = PM_EFFORT, timestep: float | None = None) -> Reach:
    """A 2-D point mass (T&J 2002 Suppl. §2 scales: sensors σs·[1 cm, 10 cm/s, 1 N] per 10-ms
    reading, 4-step hard delay at 10 ms, 40-ms MuJoCo muscle plus one extra 40-ms stage) reaching
    a target held in a target block ``"target"`` (2 states), so that
    :class:`~mjofc.tasks.sim.closed_loop.TargetJump` can move it.

    Units (each converted at the plant's Δt by :mod:`mjofc.models.units`): ``delay`` s, the total
    sensory latency (hard delay latency/Δt − 1 steps; ``delay_steps`` sets the hard delay in steps
    instead); ``motor_noise`` √s, the density of the signal-dependent motor noise (s.d. per step
    motor_noise/√Δt: 0.04 √s is T&J's σu = 0.4 per 10-ms step); ``sensor_scale`` σs, a multiple of
    the readings' s.d. at 10-ms intervals (per reading at Δt: ×√(10 ms/Δt)); ``hold`` s;
    ``hold_weight`` s⁻¹, the weight per second of the squared position error (m⁻²; the velocity
    ×0.1 s, the forces ×0.01 N⁻¹·m) over the hold; ``effort`` N⁻² s⁻¹ on ∫|u|² dt (the default
    :data:`PM_EFFORT` is T&J's R = r/N with r = 1e-4 over the N = 51 steps of a 0.5-s reach at
    10 ms, as a rate); ``timestep`` s, the plant's step (None: the MJCF's 10 ms).
    """
    target = _vector("target", target, 2, "(x, y) in m")
    real_number("duration", duration, positive=True, unit="s")
    real_number("damping", damping, minimum=0)
    real_number("motor_noise", motor_noise, minimum=0, unit="√s, a fraction of the command")
    real_number("sensor_scale", sensor_scale, minimum=0, unit="a multiple of the sensor s.d.")
    real_number("hold", hold, minimum=0, unit="s")
    real_number("hold_weight", hold_weight, minimum=0, unit="per s")
    real_number("effort", effort, positive=True, unit="N⁻² per s")
    params = {"damping": damping, "timestep": timestep}
    model = models.load("point_mass_2d", **params)
    lin = linearize(model, None)
    dt = lin.dt
    N = _n_points(duration, dt)
    d_steps = _delay_steps(delay, dt, delay_steps)
    sensors = SensorModel(("q_x", "q_y", "dq_x", "dq_y", "force_x", "force_y"),
                          units.reading_sd(sensor_scale, dt) * np.array([0.01, 0.01, 0.1, 0.1, 1.0, 1.0]),
                          delay_steps=d_steps, name="proprio")
    lqg = assemble(model, lin, sensors, muscle=MuscleStage(0.04, hold="exact"),
                   motor_noise=MotorNoise(units.sd_per_step(motor_noise, dt)), targets={"target": 2})
    E = np.vstack([lqg.error("hand_pos", "target", [0, 1]), 0.1 * lqg.quantity("hand_vel", [0, 1]),
                   0.01 * lqg.quantity("force_x"), 0.01 * lqg.quantity("force_y")])
    Q = np.zeros((N, lqg.n, lqg.n))
    Q[-max(1, int(round(hold / dt))):] = units.weight_per_step(hold_weight, dt) * E.T @ E
    prob = lqg.problem(Q, units.weight_per_step(effort, dt) * np.eye(2), x1=lqg.initial_state(target=target))
    policy = solve_finite_horizon(prob.A, prob.B, prob.H, prob.Q, prob.R, prob.x1, prob.S1, C=prob.C,
                                  sensor_cov=prob.sensor_cov)
    start = lin.s0[models.sensor_slice(model, "hand_pos")][:2]
    return Reach(model, lqg, policy, start, target, target.copy(), _xy0(target))


def _solve(lqg: LQGModel, Q, R, x1=None, process_cov=None) -> FiniteHorizonPolicy:
    prob = lqg.problem(Q, R, x1=x1, process_cov=process_cov)
    return solve_finite_horizon(prob.A, prob.B, prob.H, prob.Q, prob.R, prob.x1, prob.S1, C=prob.C,
                                sensor_cov=prob.sensor_cov, process_cov=prob.process_cov)


DT_LI = 0.001  # s: the step of Li et al. 2018's single-joint arm, at which its per-step values are stated


def single_joint_reach(target_angle: float = 0.5, duration: float = 0.6, *, motor_noise: float = 0.2,
                       delay: float = 0.021, delay_steps: int | None = None, hold: float = 0.1,
                       effort: float = 1e-4, timestep: float | None = None) -> Reach:
    """Li et al. 2018's single-joint arm (I = 0.25 kg·m², b = 0.2 kg·m²/s, Δt = 1 ms): rotate to
    ``target_angle`` rad (the hand, 0.35 m from the joint, moves 0.35·θ). Proprioception of
    angle, velocity and torque, readings of s.d. [0.005 rad, 0.05 rad/s, 0.1 N·m] at 1-ms
    intervals; MuJoCo's 40-ms muscle plus a 30-ms stage.

    Units (stated at Li's step :data:`DT_LI` = 1 ms and converted at the plant's Δt by
    :mod:`mjofc.models.units`): ``motor_noise``, the fraction of the command per 1-ms step of the
    signal-dependent motor noise (a density motor_noise·√(1 ms); per step at Δt:
    ×√(1 ms/Δt)); the sensor s.d. likewise per 1-ms reading (×√(1 ms/Δt) per reading at Δt);
    ``delay`` s, the total sensory latency (hard delay latency/Δt − 1 steps, 20 at 1 ms;
    ``delay_steps`` sets the hard delay in steps instead); ``hold`` s, the final hold over which
    the squared angle error (rad⁻²; the velocity ×0.2 s) is averaged (a weight of 1/hold per s);
    ``effort``: r of T&J's R = r/N over the N time points, the weight of the time average of
    u² ((N·m)⁻²), the same at any Δt; ``timestep`` s, the plant's step (None: the MJCF's 1 ms)."""
    real_number("target_angle", target_angle, unit="rad")
    real_number("duration", duration, positive=True, unit="s")
    real_number("motor_noise", motor_noise, minimum=0, unit="a fraction of the command per 1-ms step")
    real_number("hold", hold, positive=True, unit="s")
    real_number("effort", effort, positive=True, unit="(N·m)⁻² on the time average of u²")
    model = models.load("single_joint_arm", timestep=timestep)
    lin = linearize(model, "start")
    dt = lin.dt
    N, hold_steps = _n_points(duration, dt), units.hold_steps(hold, dt)
    d_steps = _delay_steps(delay, dt, delay_steps)
    sensors = SensorModel(("q_hinge", "dq_hinge", "force_hinge"),
                          units.reading_sd(1.0, dt, DT_LI) * np.array([0.005, 0.05, 0.1]),
                          delay_steps=d_steps, name="proprio")
    lqg = assemble(model, lin, sensors, muscle=MuscleStage(0.03, hold="exact"),
                   motor_noise=MotorNoise(units.reading_sd(motor_noise, dt, DT_LI)), targets={"target": 1})
    E = np.vstack([lqg.error("q_hinge", "target"), 0.2 * lqg.quantity("dq_hinge")])
    Q = np.zeros((N, lqg.n, lqg.n))
    Q[-hold_steps:] = E.T @ E / (hold / dt)  # the mean over the hold: 1/hold per s
    policy = _solve(lqg, Q, effort / N * np.eye(1), x1=lqg.initial_state(target=[target_angle]))
    start = lin.s0[models.sensor_slice(model, "hand_pos")][:2]
    data = mujoco.MjData(model)
    data.qpos[:] = target_angle
    mujoco.mj_kinematics(model, data)
    hand = data.site_xpos[models.site_id(model, "hand")].copy()
    return Reach(model, lqg, policy, start, np.array([target_angle]), np.array([target_angle]), hand[None])


def pole_effort(dt: float, r: float = 2e-5) -> float:
    """T&J's effort weight r (printed 0.00002 for Sims 7–10) on the pole's ``ctrl`` (newtons):
    their u enters f' = e^{−Δt/τ} f + u, i.e. u = (1 − e^{−Δt/τ}) ctrl ≈ 0.221 ctrl, so the
    weight on ctrl is r (1 − e^{−Δt/τ})²."""
    return r * (1 - np.exp(-dt / telescopic_pole.TAU)) ** 2


def pole_targets(M: int = 3, *, times=(0.25, 0.5, 0.75, 1.0), offsets=(0.3, 0.3, -0.3, 0.0),
                 sigma: float = 0.5, effort: float | None = None) -> Reach:
    """Todorov & Jordan 2002 Sim 7 on the MJCF telescopic pole: the end effector passes targets
    P + offsets at ``times`` (P = 0.3·M, the start height; offsets as printed in Suppl. §3).
    σs = σu = 0.5 (motor noise 50 % per actuator), no extra delay; sensors: the length,
    velocity and force of every actuator. ``effort``: r of R = r/T·I on ``ctrl`` (newtons);
    default :func:`pole_effort` (T&J's r = 0.00002 on their u, which is 0.221 times our ctrl)."""
    M = telescopic_pole.validate_M(M)
    try:
        t_arr = np.asarray(times, float)
    except (TypeError, ValueError):
        t_arr = np.zeros(0)
    if t_arr.ndim != 1 or not len(t_arr) or not np.isfinite(t_arr).all() or t_arr[0] < 0 \
            or np.any(np.diff(t_arr) <= 0) or not t_arr[-1] > 0:
        raise ValueError(f"times must be finite increasing times >= 0 (s), the last > 0; got {times!r}")
    _vector("offsets", offsets, len(t_arr), "one height offset (m) per time in times")
    real_number("sigma", sigma, minimum=0, unit="noise s.d. scale")
    if effort is not None:
        real_number("effort", effort, positive=True)
    model = models.load("telescopic_pole", M=M)
    lin = linearize(model, "start")
    elems = models.actuator_names(model)
    sensed = [f"len_{e}" for e in elems] + [f"vel_{e}" for e in elems] + [f"force_{e}" for e in elems]
    k = len(elems)
    sensors = SensorModel(tuple(sensed), sigma * np.concatenate([np.full(k, 0.01), np.full(k, 0.1), np.full(k, 1.0)]),
                          name="proprio")
    lqg = assemble(model, lin, sensors, motor_noise=MotorNoise(sigma))
    dt = lin.dt
    N = int(round(times[-1] / dt)) + 1
    P = 0.3 * M
    Q = np.zeros((N, lqg.n, lqg.n))
    scale = 1.0 / (len(times) + 2)  # T&J: 1/(P+2) for P positional constraints
    for t, off in zip(times, offsets):
        E = lqg.error("hand_pos", P + off, [2])
        Q[int(round(t / dt))] += scale * E.T @ E
    if effort is None:
        effort = pole_effort(dt)
    policy = _solve(lqg, Q, effort / N * np.eye(model.nu))
    heights = P + np.asarray(offsets)
    world = np.column_stack([np.zeros(len(heights)), np.zeros(len(heights)), heights])
    return Reach(model, lqg, policy, np.array([P]), heights, lin.qpos0.copy(), world)
