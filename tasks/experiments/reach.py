"""A point-to-point reach for any plant, with its costs stated in task space and solved by
iterative LQG (:func:`mjofc.controllers.ilqg.ilqg`) along the mean path.

The plant is a registered one or an MJCF file (:func:`mjofc.models.load`, which adds the
sensors and muscle filters a plant from elsewhere lacks); its hand is the site ``site``. The
hand starts where the keyframe ``"start"`` puts it, p0, and should end in a bar-shaped target
at g = p0 + ``target`` (m; 2-D offsets lie in the x-y plane): half-widths ``target_size`` =
(along, across) along the direction of motion and across it (to its right, seen from above,
and the third axis).

Cost (dimensionless; every weight below is relative to the target term):

* **target**: the mean over the last ``hold`` s of Σ_k ((p - g)·e_k / h_k)², e_k the target's
  axes and h_k its half-widths: a hand held on the target's edge along one axis costs 1. The
  position weight along an axis is 1/h_k² (m⁻²), so a wide target tolerates lateral error;
* **stop** (s²/m²): ``stop`` × the mean of |v|² over the hold (v the hand's velocity): with
  the default 100, 0.1 m/s costs as much as the target's edge;
* **posture** (rad⁻², m⁻² for slide joints): ``posture`` × the mean over the movement of
  |q - q_start|². The task terms leave a redundant arm's null space (a three-link arm's
  wrist) to the effort alone, which barely curves it: the Gauss–Newton model of iterative LQG
  is then nearly flat there and its steps overshoot. With the default 0.1 (a joint held 1 rad
  off its start for the whole movement costs a tenth of the target's edge) the driver
  converges on the three-link arm of ``scripts/examples`` in a few iterations; with 0.01 it
  needs about twenty; with 0 it drifts along the null space and warns that it has not
  converged;
* **effort** ((N·m)⁻² s⁻¹, N⁻² s⁻¹ for slide joints; per excitation² per second for a muscle
  plant): ``effort`` × ∫|u|² dt, u the commanded actuator forces (or muscle excitations in
  [0, 1]). Its default depends on what each u is (:data:`EFFORT`): for a force 0.1, so that
  commanding 1 N·m on one joint for 1 s costs a tenth of the target's edge; for a MuJoCo muscle
  (:func:`mjofc.models.plant_check.is_muscle`) 1, one muscle fully excited for 1 s costing as
  much as the target's edge (a plant with both kinds gets each its own; at 0.1 excitations are
  nearly free and the six-muscle arm's driver converges in only 4 of 8 center-out directions,
  ``tests/test_muscle_reach.py``). The default reach of the two-link arm (10 cm in 0.5 s, mean commands
  peaking near 2 N·m) spends 0.22 of its expected cost of 0.49 on effort: accuracy is traded
  against effort, the premise of the minimum intervention principle (Todorov & Jordan 2002).
  A much cheaper effort (1e-3) makes a nearly effort-free controller that corrects every
  deviation, wide target or not.

The hand's position and velocity are nonlinear in the joint state; the cost uses their
Gauss–Newton quadratic along the nominal path (:func:`mjofc.models.plant_path.quantity_along_path`),
the dynamics their linearization along it (:func:`mjofc.models.lqg_model.along_path`), and the
driver iterates both until the path is a fixed point (``relinearize``: its largest number of
iterations; 0 solves the start-posture model once).

Senses: proprioception of every joint's angle and velocity and every actuator's force, with an
extra delay of ``delay`` s (a hard shift, rounded to whole time steps). Noises are in physical
units and converted at the plant's Δt once, by :mod:`mjofc.models.units`, so ``timestep``
changes the discretization, not the model:

* sensors: ``sensor_noise`` × :data:`SENSOR_SD` = (0.005 rad, 0.05 rad/s, 0.5 N·m), the s.d. of
  readings at 10-ms intervals (:data:`~mjofc.models.units.DT_REF`; the two-link reach's values),
  i.e. a density of SENSOR_SD·√(10 ms); per reading at Δt ×√(10 ms/Δt)
  (:func:`~mjofc.models.units.reading_sd`);
* motor noise: ``motor_noise`` (√s), the density of a signal-dependent noise on each actuator's
  command (Todorov & Jordan 2002): s.d. motor_noise/√Δt × the command per step
  (:func:`~mjofc.models.units.sd_per_step`); the default 0.02 √s is 20 % per 10-ms step;
* the estimator is designed with a process noise of ``model_noise`` rad/s per √s on the joint
  velocities (a diffusion; s.d. model_noise·√Δt per step, :func:`~mjofc.models.units.increment_sd`:
  the default 2 is 0.2 rad/s per 10-ms step) for unmodelled dynamics (force fields, pulses), so
  it follows the senses rather than its forward model alone; the effort weight is per second
  (R = effort·Δt per step, :func:`~mjofc.models.units.weight_per_step`) and the other costs are
  means over time.

At Δt = 10 ms (the registered plants' default ``timestep``, except ``single_joint_arm``'s 1 ms)
the per-step values are exactly 20 % motor noise, SENSOR_SD per reading, 0.2 rad/s of design
process noise and R = effort × 0.01 s. A plant whose own step is not 10 ms
(``single_joint_arm``, an MJCF file at MuJoCo's default 2 ms) gets the same physical noise,
hence larger s.d. per step than 0.2 and SENSOR_SD. With the default design process noise the
estimator's velocity bandwidth (≈ 2/(0.05·√0.01) = 400 s⁻¹) is above a 10-ms sampling rate, so
the closed loop's cost still depends on Δt (as ``arm_reach``'s does, see ``tests/test_units.py``);
with a design noise the step resolves (``model_noise`` 0.1) the two-link arm gives the same
end-point s.d. and mean cost at 10 and 5 ms within Monte Carlo error, up to a first-order
discretization error (``tests/test_reach_units.py``).
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import mujoco
import numpy as np

from ... import models
from ...controllers._checks import real_number
from ...controllers.ilqg import ILQGResult, ilqg, plain_passes, solve
from ...models.adapt import is_plant_file
from ...models.plant_check import is_muscle
from ...models.linearize import linearize
from ...models.lqg_model import assemble
from ...models.plant_path import PathLinearizer, quantity_along_path, rest_path, rollout, site_path
from ...models import units
from ...models.sensors import MotorNoise, SensorModel
from ..sim.runtime import command_limits
from .reaching import Reach, _n_points, _steps

__all__ = ["TaskReach", "ReachSetup", "build", "setup", "solve_setup", "plan_metrics", "PlanMismatchWarning",
           "DEFAULTS", "EFFORT", "WEIGHT_UNITS", "SENSOR_SD", "PATH_TOL", "COST_TOL", "PLAN_TOLERANCE"]

#: The driver's convergence tolerances: the hand path (m) and the expected cost (relative).
PATH_TOL, COST_TOL = 1e-4, 1e-4

#: s.d. of the senses at ``sensor_noise=1``, per reading at 10-ms intervals (units.DT_REF): joint
#: angle (rad), velocity (rad/s), actuator force (N·m); per reading at Δt ×√(10 ms/Δt).
SENSOR_SD = (0.005, 0.05, 0.5)

DEFAULTS = dict(site="hand", target=(0.0, 0.1), duration=0.5, hold=0.1, target_size=(0.01, 0.01),
                posture=0.1, stop=100.0, effort=None, motor_noise=0.02, sensor_noise=1.0, delay=0.02,
                model_noise=2.0, relinearize=30, timestep=None, tau=None)

#: The default effort weight per second by what a command is: a force (N·m or N) or a MuJoCo
#: muscle's excitation (``effort=None``: chosen per actuator of the plant).
EFFORT = {"force": 0.1, "excitation": 1.0}

#: The unit and scale of every weight (module docstring); the ``reach`` task's "Units:" section,
#: which ``mjofc list`` shows, states the same.
WEIGHT_UNITS = {
    "target_size": "(along, across) half-widths, m; position weight 1/h² (m⁻²): the target's edge costs 1",
    "stop": "s²/m² on the mean squared hand speed over the hold; 100: 0.1 m/s costs 1",
    "posture": "rad⁻² on the mean squared joint deviation from the start posture (redundant arms)",
    "effort": "(N·m)⁻² s⁻¹ on ∫|u|² dt (per excitation² s⁻¹ for muscles); default by the plant: "
              "0.1 for forces (1 N·m for 1 s costs 0.1), 1 for muscles",
}


@dataclass(frozen=True, eq=False)
class TaskReach(Reach):
    """:class:`~mjofc.tasks.experiments.reaching.Reach` (``start``, ``target``: the hand's world
    positions (3,), m) with: site (the hand), axes (3, 3) the target's unit axes as rows
    (along the motion, to its right, the third), half_widths (3,) m, plan (N, 3) the planned
    mean hand path (the policy's linear model), ilqg (the driver's :class:`ILQGResult`, None
    with ``relinearize=0``), notes (what :func:`mjofc.models.load` changed in the plant),
    weights (the cost weights used)."""

    site: str = "hand"
    axes: np.ndarray = None
    half_widths: np.ndarray = None
    plan: np.ndarray = None
    ilqg: ILQGResult | None = None
    notes: tuple = ()
    weights: dict = None


def _axes(offset: np.ndarray) -> np.ndarray:
    """Rows: the direction of motion, its right (d × z; x when the motion is vertical), the third."""
    n = np.linalg.norm(offset)
    along = offset / n if n > 0 else np.array([0.0, 1.0, 0.0])
    right = np.cross(along, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([1.0, 0.0, 0.0])
    return np.array([along, right, np.cross(right, along)])


def _load(plant, site: str, timestep: float | None = None, tau: float | None = None):
    """The compiled plant (at ``timestep`` s and actuator time constant ``tau`` s; None: its
    own) and what loading it changed; refuses a plant that breaks a convention."""
    if not isinstance(plant, str) and not is_plant_file(plant):
        raise ValueError(f"plant must be a registered plant name ({', '.join(models.names())}) or the path of an "
                         f"MJCF file; got {plant!r}")
    file = is_plant_file(plant) and plant not in models.names()
    params = ({"site": site} if file else {}) | ({} if tau is None else {"tau": tau})
    model = models.load(plant, timestep=timestep, **params)  # a file: warns
    notes = tuple(models.adaptations(plant, site=site)) if file else ()
    problems = models.check(model, site)
    if problems:
        raise ValueError(f"plant {plant!r} breaks mjofc's conventions: " + "; ".join(problems))
    return model, notes


@dataclass(frozen=True, eq=False)
class ReachSetup:
    """Everything the driver needs (:func:`setup`): the plant ``model`` and its LQG model
    ``lqg0`` at the start posture; ``linearize`` (x_path, u_path) -> LQGProblem (dynamics and
    task-space cost along a path, the plant's own noise), ``design`` (problem -> policy, the
    estimator designed with the model noise), ``rollout`` (policy -> noise-free run on MuJoCo),
    ``distance`` (the largest hand-path change, m) and the starting nominal ``x0``, ``u0``
    (the start posture held); the hand's ``start`` and ``goal`` (3,) m, the target's ``axes``
    and ``half_widths``, ``notes`` (plant changes), ``weights``, ``passes`` (``relinearize``)."""

    model: mujoco.MjModel
    lqg0: object
    linearize: PathLinearizer
    design: object
    rollout: object
    distance: object
    x0: np.ndarray
    u0: np.ndarray
    site: str
    start: np.ndarray
    goal: np.ndarray
    axes: np.ndarray
    half_widths: np.ndarray
    notes: tuple
    weights: dict
    passes: int

    def hand_path(self, x_path) -> np.ndarray:
        """The hand's world positions (N, 3) along a state path (N, n)."""
        return site_path(self.lqg0, self.model, x_path, self.site)

    def plain(self, passes: int) -> list:
        """The plain relinearization (:func:`mjofc.controllers.ilqg.plain_passes`): the policies
        of ``passes`` + 1 solves, each along the previous one's linear-model mean path."""
        return plain_passes(self.linearize, self.x0, self.u0, passes, solve_fn=self.design)


def build(plant="two_link_arm", **options) -> TaskReach:
    """Build and solve the reach (module docstring); ``options`` and their defaults:
    :data:`DEFAULTS`. Raises ``ValueError`` naming a bad option or the plant's problems;
    warns (:class:`~mjofc.controllers.ilqg.ILQGWarning`) when the driver does not converge."""
    return solve_setup(setup(plant, **options))


def setup(plant="two_link_arm", **options) -> ReachSetup:
    """The plant, LQG model, costs and driver callables of the reach (:class:`ReachSetup`),
    options checked; :func:`solve_setup` solves it."""
    unknown = [k for k in options if k not in DEFAULTS]
    if unknown:
        raise ValueError(f"unknown reach option {unknown[0]!r}; options: plant, {', '.join(DEFAULTS)}")
    o = {**DEFAULTS, **options}
    site = o["site"]
    if not isinstance(site, str):
        raise ValueError(f"site must be a site name (str); got {site!r}")
    offset = _offset(o["target"])
    h = _pair("target_size", o["target_size"])
    duration = real_number("duration", o["duration"], positive=True, unit="s")
    hold = real_number("hold", o["hold"], positive=True, unit="s")
    w = {k: real_number(k, o[k], minimum=0) for k in ("posture", "stop")}
    if o["effort"] is not None:
        w["effort"] = real_number("effort", o["effort"], positive=True,
                                  unit="(N·m)⁻² s⁻¹, or per excitation² s⁻¹")
    motor_noise = real_number("motor_noise", o["motor_noise"], minimum=0, unit="√s, a density on the command")
    sensor_noise = real_number("sensor_noise", o["sensor_noise"], minimum=0,
                               unit="a multiple of SENSOR_SD at 10-ms readings")
    delay = real_number("delay", o["delay"], minimum=0, unit="s")
    model_noise = real_number("model_noise", o["model_noise"], minimum=0, unit="rad/s per √s")
    passes = _steps("relinearize", o["relinearize"], "iterations of iterative LQG")
    timestep = o["timestep"]
    if timestep is not None:
        timestep = real_number("timestep", timestep, positive=True, unit="s, the plant's step; None: its own")

    tau = o["tau"]
    if tau is not None:  # the plant's actuator filters (a muscle plant: its activation), s
        tau = real_number("tau", tau, positive=True, unit="s, the actuators' time constant; None: the plant's")
    model, notes = _load(plant, site, timestep, tau)
    if o["effort"] is None:  # the default, by what each command is: a muscle's excitation or a force
        per = [EFFORT["excitation" if is_muscle(model, i) else "force"] for i in range(model.nu)]
        w["effort"] = per[0] if len(set(per)) == 1 else tuple(per)
    lin = linearize(model, "start")
    dt = lin.dt
    N, n_hold = _n_points(duration, dt), units.hold_steps(hold, dt)
    if n_hold > N - 1:
        raise ValueError(f"hold ({hold:g} s) must be shorter than the duration ({duration:g} s)")
    joints, acts = models.joint_names(model), models.actuator_names(model)
    names = tuple(f"q_{j}" for j in joints) + tuple(f"dq_{j}" for j in joints) + tuple(f"force_{a}" for a in acts)
    sd_ref = np.concatenate([np.full(len(joints), SENSOR_SD[0]), np.full(len(joints), SENSOR_SD[1]),
                             np.full(len(acts), SENSOR_SD[2])])
    sd = units.reading_sd(sensor_noise, dt) * sd_ref  # per reading at dt: the same density as at 10 ms
    sensors = SensorModel(names, sd, delay_steps=int(round(delay / dt)), name="proprio")
    lqg0 = assemble(model, lin, sensors, motor_noise=MotorNoise(units.sd_per_step(motor_noise, dt)))
    start = lin.s0[models.sensor_slice(model, f"{site}_pos")].copy()
    goal = start + offset
    axes = _axes(offset)
    half = np.array([h[0], h[1], h[1]])
    c = lqg0.blocks["const"].start
    weight_hold = np.zeros(N)
    weight_hold[-n_hold:] = 1.0 / n_hold
    qb = lqg0.blocks["qpos"]

    def cost(x_path, lins):
        """Q (N, n, n): the task-space cost linearized along ``x_path`` (module docstring)."""
        Ep = quantity_along_path(lqg0, model, x_path, f"{site}_pos", lins=lins)
        Ep[:, :, c] -= goal
        Et = np.einsum("kd,tdn->tkn", axes / half[:, None], Ep)
        Ev = quantity_along_path(lqg0, model, x_path, f"{site}_vel", lins=lins)
        Q = weight_hold[:, None, None] * (np.einsum("tki,tkj->tij", Et, Et)
                                          + w["stop"] * np.einsum("tki,tkj->tij", Ev, Ev))
        if w["posture"]:
            Q[:, qb, qb] += w["posture"] / N * np.eye(qb.stop - qb.start)
        return Q

    R = units.weight_per_step(1.0, dt) * np.diag(np.broadcast_to(np.asarray(w["effort"], float), (model.nu,)))
    W = np.zeros((lqg0.n, lqg0.n))
    W[lqg0.blocks["qvel"], lqg0.blocks["qvel"]] = units.increment_sd(model_noise, dt) ** 2 * np.eye(model.nv)
    linearizer = PathLinearizer(lqg0, model, cost, R)  # the plant's own noise: what the driver's merit counts

    def design(problem, box=None):  # the estimator designed with the extra process noise W
        return solve(dataclasses.replace(problem, process_cov=W), box=box)

    def hand_change(xa, xb):
        return float(np.max(np.linalg.norm(site_path(lqg0, model, xa, site) - site_path(lqg0, model, xb, site),
                                           axis=1)))

    x0, u0 = rest_path(lqg0, N)
    return ReachSetup(model=model, lqg0=lqg0, linearize=linearizer, design=design,
                      rollout=lambda pol: rollout(lqg0, model, pol), distance=hand_change, x0=x0, u0=u0, site=site,
                      start=start, goal=goal, axes=axes, half_widths=half, notes=notes,
                      weights=dict(w, target_size=tuple(h)), passes=passes)


def solve_setup(s: ReachSetup, **driver) -> TaskReach:
    """Solve ``s``: the driver (:func:`mjofc.controllers.ilqg.ilqg`, at most ``s.passes``
    iterations; ``driver``: its other arguments) or, with ``passes == 0``, the start-posture
    model once. Where the plant's actuators are ``ctrllimited`` the driver gets their range as
    control bounds (``u_min``, ``u_max``: control-limited iterative LQG, Tassa, Mansard &
    Todorov 2014), so the plan keeps every command inside it."""
    result, path = None, (s.x0, s.u0)
    if s.passes == 0:
        policy = s.design(s.linearize(s.x0, s.u0))
    else:
        driver = dict(dict(path_tol=PATH_TOL, cost_tol=COST_TOL), **driver)
        metric = np.zeros((s.lqg0.n, s.lqg0.n))  # regularize the joint path, per rad²
        qb = s.lqg0.blocks["qpos"]
        metric[qb, qb] = np.eye(qb.stop - qb.start)
        limits = command_limits(s.lqg0, s.model)
        if limits is not None:
            driver = dict(dict(u_min=limits[0], u_max=limits[1]), **driver)
        result = ilqg(s.linearize, s.rollout, s.x0, s.u0, solve_fn=s.design, distance=s.distance,
                      metric=metric, const=s.lqg0.blocks["const"].start, max_iter=s.passes, **driver)
        path, policy = result.design_path, result.policy
    lqg = s.linearize.lqg_along(*path)  # the internal model: the plant along the path the policy was solved on
    q_end = s.lqg0.lin.qpos0 + policy.x_mean[-1, s.lqg0.blocks["qpos"]]
    return TaskReach(model=s.model, lqg=lqg, policy=policy, start=s.start, target=s.goal, q_target=q_end,
                     world_targets=s.goal[None], site=s.site, axes=s.axes, half_widths=s.half_widths,
                     plan=s.hand_path(policy.x_mean), ilqg=result, notes=s.notes, weights=s.weights)


def _offset(value) -> np.ndarray:
    try:
        v = np.asarray(value, float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape not in ((2,), (3,)) or not np.isfinite(v).all():
        raise ValueError(f"target must be the hand's offset from its start, 2 or 3 finite numbers (m); got {value!r}")
    return np.concatenate([v, np.zeros(3 - len(v))])


def _pair(name: str, value) -> tuple[float, float]:
    try:
        v = np.asarray(value, float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (2,) or not np.isfinite(v).all() or not np.all(v > 0):
        raise ValueError(f"{name} must be (along, across) half-widths > 0 in m; got {value!r}")
    return float(v[0]), float(v[1])


def _on_bound(reach, result) -> dict:
    """For a plant with a ``ctrlrange``: ``plan_commands_on_bound`` (how many of the plan's
    (N-1) × m commands sit on a bound, within 1e-9 of its width), ``plan_commands`` (their
    number) and ``ctrl_on_bound_fraction`` (the fraction of the closed loop's ``ctrl`` values,
    all trials and steps, on a bound — clamped there). {} without a ``ctrlrange``."""
    model, run = reach.model, reach.ilqg
    if not np.any(model.actuator_ctrllimited):
        return {}
    lim = np.asarray(model.actuator_ctrllimited, bool)
    lo, hi = model.actuator_ctrlrange[lim, 0], model.actuator_ctrlrange[lim, 1]
    tol = 1e-9 * (hi - lo)

    def on(ctrl):
        c = ctrl[..., lim]
        return (np.abs(c - lo) <= tol) | (np.abs(c - hi) <= tol)
    out = {"ctrl_on_bound_fraction": float(on(np.asarray(result.ctrl)).mean())}
    if run is not None:
        planned = reach.lqg.lin.ctrl0 + np.asarray(run.u_path)
        out.update(plan_commands_on_bound=int(on(planned).sum()), plan_commands=int(planned[..., lim].size))
    return out


#: A MuJoCo mean hand path farther than this from the plan (beyond 3 standard errors) is warned about (m).
PLAN_TOLERANCE = 0.005


class PlanMismatchWarning(UserWarning):
    """The MuJoCo mean hand path departs from the planned one (:func:`plan_metrics`)."""


def plan_metrics(reach, result) -> dict:
    """``ilqg_iterations``, ``ilqg_converged`` (None: no driver) and ``plan_vs_plant_max_m``,
    the largest distance between the planned mean hand path (``reach.plan``) and the mean over
    the trials of ``result`` (a closed loop on MuJoCo) — {} for a reach without a plan. Warns
    (:class:`PlanMismatchWarning`) when, with no perturbation acting, that distance exceeds
    :data:`PLAN_TOLERANCE` by more than 3 standard errors of the mean path: the linear model the
    controller was designed on does not describe the movement (a driver that did not converge,
    a joint limit reached, a plant the conventions do not fit)."""
    plan, site = getattr(reach, "plan", None), getattr(reach, "site", None)
    if plan is None or site not in result.hand:
        return {}
    path = result.hand[site]
    d = np.linalg.norm(path.mean(0) - plan, axis=1)
    T = path.shape[0]
    se = np.sqrt(path.var(axis=0, ddof=1).sum(axis=1) / T) if T > 1 else np.zeros(len(d))
    run = reach.ilqg
    out = {"ilqg_iterations": 0 if run is None else run.iterations,
           "ilqg_converged": None if run is None else bool(run.converged), "plan_vs_plant_max_m": float(d.max())}
    out.update(_on_bound(reach, result))
    k = int(np.argmax(d - 3 * se))
    perturbed = any(np.any(F) for F in result.perturbation.values())
    if d[k] - 3 * se[k] > PLAN_TOLERANCE and not perturbed:
        warnings.warn(PlanMismatchWarning(
            f"the MuJoCo mean hand path departs from the plan by {1e3 * d[k]:.1f} mm at t = {result.t[k]:.3f} s "
            f"(more than {1e3 * PLAN_TOLERANCE:g} mm beyond 3 s.e.): the controller's linear model does not describe "
            f"this movement" + (" (relinearize=0: the start-posture model only)" if run is None else
                                "" if run.converged else " (iterative LQG did not converge)")),
            stacklevel=2)
    return out
