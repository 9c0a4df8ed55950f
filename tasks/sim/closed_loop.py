"""The batched closed loop on the nonlinear MuJoCo plant.

All trials run in one ``mujoco.batch.Batch``; each control step is one set of numpy operations
over trials and one ``Batch.step()`` (no per-trial Python loop)::

    MuJoCo sensor readings s  → sensor model (delay, noise)        → y
    estimator (policy's K with the LQG model's A, B, H)            → x̂   (knows no force field)
    u = -L[t] x̂ + l[t]  → motor noise → muscle stage → ctrl;  perturbations → xfrc_applied
    Batch.step()

Where actuators are ``ctrllimited``, u is clamped to their range before the motor noise (the
controller issues, and its estimator integrates, commands the plant can take) and ``ctrl`` after
it, as MuJoCo clamps it (:func:`~mjofc.tasks.sim.runtime.command_limits`); ``ctrl`` records the
clamped values. Plants without a ``ctrlrange`` run exactly as without the clamp.

How the plant is stepped (:func:`stepping`). The controller needs the readings s[t] of the state
x[t] before the step from x[t]. ``mj_step`` computes the sensors of the state it starts from, so
when y[t] depends on the delay states alone (every modality delayed by a step or more, or
filtered: Fd = 0) and every sensor read is a function of the state alone (position and velocity
sensors; the forces of actuators with activation dynamics, computed from ``act``, not ``ctrl``),
s[t] is taken from step t's own computation, after it: one forward pass per step. Perturbation
forces need the site's position and velocity before the step: then each step also computes the
position and velocity stages of the new state (``mjSTAGE_VEL``), and the acceleration-stage
readings of x[t] come from the step. Otherwise (a modality without delay, or a sensor that depends
on the controls) each step ends with ``mj_forward`` of the new state (``mjSTAGE_ACC``). The three
give the same numbers, bit for bit. For the first two the batch keeps no ``MjData`` per trial
(``persistent=False``): each simulation's state is copied into a per-thread ``MjData`` that stays
in cache, about twice as fast as one ``MjData`` per trial for a thousand two-link arms. After a
forward pass of every new state a batch with one ``MjData`` per trial continues the next step from
it instead of computing it again, which pays for smaller batches, so the third keeps them.

Axis order of every result array: (trials, time, ...). ``x`` is the true state in the LQG
model's coordinates (plant deviation, muscle, constant, sensor delay states), so results can be
compared with the linear Monte Carlo of :mod:`mjofc.controllers.linear_sim`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import mujoco.batch
import numpy as np

from ...controllers._threads import one_blas_thread, physics_threads
from ...controllers.errors import BadInput, RuntimeFailure, check_memory
from ...controllers.linear_sim import realized_cost
from ...models.lqg_model import LQGModel
from ...models.sensors import MotorNoise
from .perturbations import Perturbation
from .runtime import (Estimator, Gate, PlantArrays, Sensorimotor, TargetJump, check_gates, check_jumps,
                      check_perturbations, command_limits, gate_mask, lqg_state)

__all__ = ["ClosedLoopResult", "SimulationDiverged", "Gate", "TargetJump", "run_closed_loop", "check_model_matches",
           "invalid_reason", "noise_free_body", "VALID_COST_FACTOR", "MAX_HAND_SPEED"]


def noise_free_body(lqg: LQGModel, *, motor: bool = True) -> LQGModel:
    """``lqg`` with noise-free senses (and, with ``motor``, no motor noise): passed as the body
    (``lqg``) of :func:`run_closed_loop` with ``internal=lqg``, the policy and its estimator run
    unchanged on a plant that draws no noise, i.e. the closed loop's noise-free path."""
    sms = tuple(dataclasses.replace(sm, noise_sd=(0.0,) * sm.p) for sm in lqg.sensor_models)
    return dataclasses.replace(lqg, sensor_models=sms, **({"motor_noise": MotorNoise(0.0)} if motor else {}))


class SimulationDiverged(RuntimeFailure, FloatingPointError):
    """The MuJoCo simulation produced a non-finite state; names the trial and the step."""


@dataclass(frozen=True, eq=False)
class ClosedLoopResult:
    """t (N,); qpos (T, N, nq); qvel (T, N, nv); act (T, N, na); muscle (T, N, nu) the extra
    muscle stage (zeros without one); delay_states {modality: (T, N, nz)}; ctrl (T, N-1, nu);
    u, u_noisy (T, N-1, m); xhat (T, N, n); y (T, N-1, p); hand {site: (T, N, 3)};
    hand_vel {site: (T, N, 3)}; perturbation {site: (T, N-1, 3)} force at the site (N);
    targets {target block: (T, N, k)}; meta (dict). Derived on first use: ``x`` (T, N, n), the true state in the LQG model's
    coordinates, and ``cost`` (T,) the realized cost (None without the policy's Q and R)."""

    t: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    muscle: np.ndarray
    delay_states: dict
    ctrl: np.ndarray
    u: np.ndarray
    u_noisy: np.ndarray
    xhat: np.ndarray
    y: np.ndarray
    hand: dict
    hand_vel: dict
    perturbation: dict
    targets: dict
    lqg: LQGModel
    QR: tuple | None = None
    meta: dict = field(default_factory=dict)

    @cached_property
    def x(self) -> np.ndarray:
        return lqg_state(self.lqg, self.qpos, self.qvel, self.act, self.muscle, self.delay_states, self.targets)

    @cached_property
    def cost(self) -> np.ndarray | None:
        if self.QR is None:
            return None
        return realized_cost(self.x, self.u, *self.QR)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every array of the batch by name (dict groups as ``group__site``), with the true
        state ``x`` and the realized ``cost``; what :func:`mjofc.tasks.outputs.results.save_trials`
        writes."""
        arrays = {k: getattr(self, k) for k in ("t", "qpos", "qvel", "act", "muscle", "ctrl", "u", "u_noisy",
                                                 "x", "xhat", "y")}
        for group in ("hand", "hand_vel", "perturbation", "delay_states", "targets"):
            for site, arr in getattr(self, group).items():
                arrays[f"{group}__{site}"] = arr
        if self.cost is not None:
            arrays["cost"] = self.cost
        return arrays


# MuJoCo treats a control beyond this as bad and silently replaces it by 0 (mju_isBad)
MAX_CTRL = 1e10


def _count(name: str, value, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (not a bool, a float or a string), else an error."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer; got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}; got {value}")
    return int(value)


def _bad_command(u) -> int | None:
    """The first trial whose commands are non-finite or beyond :data:`MAX_CTRL`, else None (one
    reduction; the per-trial test only when it flags something)."""
    if np.abs(u).max() < MAX_CTRL:
        return None
    return int(np.argmax(~(np.abs(u) < MAX_CTRL).all(axis=1)))


def _first_broken(qvel, clock, time: float, dt: float) -> int | None:
    """The first trial whose velocities are non-finite or whose clock is not at ``time`` (MuJoCo
    resets a simulation whose acceleration blows up), else None. Two reductions over all trials;
    the per-trial test only when they flag something."""
    if np.isfinite(qvel.sum()) and time - 0.5 * dt <= clock.min() and clock.max() <= time + 0.5 * dt:
        return None
    broken = ~np.isfinite(qvel).all(axis=1) | (np.abs(clock - time) > 0.5 * dt)
    return int(np.argmax(broken)) if broken.any() else None


_POS_VEL = (int(mujoco.mjtStage.mjSTAGE_POS), int(mujoco.mjtStage.mjSTAGE_VEL))
_ACTUATOR_FORCE_SENSORS = (int(mujoco.mjtSensor.mjSENS_ACTUATORFRC), int(mujoco.mjtSensor.mjSENS_JOINTACTFRC),
                           int(mujoco.mjtSensor.mjSENS_TENDONACTFRC))


def _needed_stages(model: mujoco.MjModel, rows: np.ndarray):
    """(stage needed, sensor type) of every sensor with a value at ``rows`` of ``sensordata``."""
    for i in range(model.nsensor):
        adr, dim = int(model.sensor_adr[i]), int(model.sensor_dim[i])
        if np.any((rows >= adr) & (rows < adr + dim)):
            yield int(model.sensor_needstage[i]), int(model.sensor_type[i])


def _state_only(model: mujoco.MjModel, rows: np.ndarray) -> bool:
    """Whether the sensor values at ``rows`` of ``sensordata`` are functions of the state (qpos,
    qvel, act) alone, whatever ``ctrl`` and the applied forces: position- and velocity-stage
    sensors, and actuator forces where every actuator has activation dynamics (its force comes
    from ``act``) and no ``actearly``."""
    acts_from_state = bool(np.all(model.actuator_dyntype != int(mujoco.mjtDyn.mjDYN_NONE))
                           and not np.any(model.actuator_actearly))
    return all(stage in _POS_VEL or (kind in _ACTUATOR_FORCE_SENSORS and acts_from_state)
               for stage, kind in _needed_stages(model, rows))


def _stage_of(model: mujoco.MjModel, rows: np.ndarray) -> mujoco.mjtStage:
    """The forward stage that makes the sensor values at ``rows`` of ``sensordata`` current:
    ``mjSTAGE_VEL`` where they are all position- or velocity-stage sensors, else ``mjSTAGE_ACC``."""
    if all(stage in _POS_VEL for stage, _ in _needed_stages(model, rows)):
        return mujoco.mjtStage.mjSTAGE_VEL
    return mujoco.mjtStage.mjSTAGE_ACC


def stepping(lqg: LQGModel, model: mujoco.MjModel, body: Sensorimotor) -> mujoco.mjtStage:
    """The stage each ``Batch.step`` of the closed loop computes at the new state (see the module
    docstring): ``mjSTAGE_NONE`` (readings taken from the step itself), ``mjSTAGE_VEL`` (the same,
    with the position and velocity of the new state for perturbations) or ``mjSTAGE_ACC``."""
    rows = np.concatenate([np.asarray(r, int).ravel() for r in lqg.sensor_rows]
                          + [np.arange(sl.start, sl.stop) for sl in (*body.hand_pos_rows.values(),
                                                                     *body.hand_vel_rows.values())])
    if not (body.delayed and _state_only(model, rows)):
        return mujoco.mjtStage.mjSTAGE_ACC
    return mujoco.mjtStage.mjSTAGE_VEL if body.perturbations else mujoco.mjtStage.mjSTAGE_NONE


def check_model_matches(lqg: LQGModel, model: mujoco.MjModel) -> None:
    """``model`` is the MJCF plant ``lqg`` was linearized from: the same dimensions (nq, nv, na,
    nu, sensor data), the sensors ``lqg`` reads under the same names at the same rows, and the
    same time step; else :class:`~mjofc.controllers.errors.BadInput` naming the mismatch."""
    lin = lqg.lin
    dims = (("nq", model.nq, lin.qpos0.size), ("nv", model.nv, lin.qvel0.size), ("na", model.na, lin.act0.size),
            ("nu", model.nu, lin.ctrl0.size), ("sensor values", model.nsensordata, lin.s0.size))
    bad = [f"{k} {a} where the LQG model has {b}" for k, a, b in dims if a != b]
    names = {model.sensor(i).name: i for i in range(model.nsensor)}
    for name, rows in lqg.sensor_index.items():
        if name not in names:
            bad.append(f"no sensor {name!r}")
            continue
        i = names[name]
        adr, dim = int(model.sensor_adr[i]), int(model.sensor_dim[i])
        if not np.array_equal(np.arange(adr, adr + dim), rows):
            bad.append(f"sensor {name!r} at rows {adr}..{adr + dim - 1} where the LQG model reads "
                       f"{int(rows[0])}..{int(rows[-1])}")
    if not np.isclose(model.opt.timestep, lqg.dt, rtol=1e-9, atol=0.0):
        bad.append(f"time step {model.opt.timestep:g} s where the LQG model has {lqg.dt:g} s")
    if bad:
        raise BadInput(f"the MuJoCo model does not match the LQG model: {'; '.join(bad[:4])}"
                       + (f" (and {len(bad) - 4} more)" if len(bad) > 4 else "")
                       + "; simulate the model the LQG model was built from")


def _bytes_needed(lqg: LQGModel, internal: LQGModel, model: mujoco.MjModel, T: int, N: int, batch: bool,
                  persistent: bool = True) -> float:
    """Memory of a run: the (trials, time) records (plant state, commands, readings, x̂ u y, the
    delay states, and the true state x and its cost derived afterwards) and, unless a batch is
    given, the batch's simulations: with ``persistent``, one ``MjData`` each (about MuJoCo's
    buffer, ``model.nbuffer``; the rest of its arena is touched only in part), else a state row
    and the bound outputs (sensors, body positions) each, the ``MjData`` being per thread."""
    floats = (model.nq + model.nv + model.na + 2 * model.nu + model.nsensordata + internal.n + internal.m + internal.p
              + 4 * lqg.n + lqg.p + lqg.m)
    per_sim = float(model.nbuffer) if persistent else 8.0 * (
        mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION) + model.nsensordata + 3 * model.nbody)
    return 8.0 * T * N * floats + (T * per_sim if batch else 0.0)


#: A run whose mean realized cost exceeds this multiple of the linear model's expected cost is
#: not valid (see :func:`invalid_reason`).
VALID_COST_FACTOR = 1e6
#: Hands faster than this (m/s, the speed of sound in air) are outside any movement these plants make.
MAX_HAND_SPEED = 343.0


def invalid_reason(result: "ClosedLoopResult", expected_cost: float | None) -> str | None:
    """Why a finished run left the region where its linear model means anything, or None.

    Two criteria, each one that a run whose plant behaves as its linearization cannot trip:

    * the mean realized cost exceeds :data:`VALID_COST_FACTOR` (10⁶) times ``expected_cost``,
      the linear model's prediction for the plant's noise. Where the linear model holds, that
      is the cost's mean, so by Markov's inequality (the cost is non-negative) the chance of a
      mean that large is at most 10⁻⁶, whatever the noise and the number of trials; deviations
      10³ times the predicted ones are left. Perturbations the controller does not know (force
      fields, target jumps) raise the cost by 10 to 10³ times in the registered tasks.
    * a hand moves faster than :data:`MAX_HAND_SPEED` (343 m/s) in some trial: the plants here
      are arms, point masses and poles moving at a few m/s.
    """
    if expected_cost is not None and result.cost is not None and expected_cost > 0:
        ratio = float(result.cost.mean()) / float(expected_cost)
        if ratio > VALID_COST_FACTOR:
            return (f"the mean realized cost is {ratio:.3g} times the linear model's expected cost (more than "
                    f"{VALID_COST_FACTOR:g}): the trajectories left the region where the linearization holds")
    for site, v in result.hand_vel.items():
        speed = np.linalg.norm(v, axis=-1)
        if speed.max() > MAX_HAND_SPEED:
            trial, step = np.unravel_index(int(np.argmax(speed)), speed.shape)
            return (f"hand {site!r} reaches {speed.max():.3g} m/s (trial {trial}, step {step}; above "
                    f"{MAX_HAND_SPEED:g} m/s): the simulation left any plausible movement")
    return None


def run_closed_loop(lqg: LQGModel, model: mujoco.MjModel, policy, n_trials: int, rng: np.random.Generator, *,
                    n_steps: int | None = None, perturbations: tuple[Perturbation, ...] = (),
                    gates: tuple[Gate, ...] = (), jumps: tuple[TargetJump, ...] = (), hand_sites: tuple[str, ...] | None = None,
                    qpos_offset: np.ndarray | None = None, internal=None, nthread: int | None = None,
                    batch: mujoco.batch.Batch | None = None, meta: dict | None = None) -> ClosedLoopResult:
    """Run ``n_trials`` trials of ``policy`` (``.L``, ``.K``, optional ``.l``; time-varying
    (N-1, ...) or stationary 2-D) on ``model`` in closed loop.

    ``internal``: the estimator's internal model (an :class:`LQGModel`; default ``lqg``).
    ``qpos_offset`` (T, nq) or (nq,): initial displacement from the operating point.
    ``perturbations`` act through ``xfrc_applied``; ``gates`` switch modalities off in windows;
    ``jumps`` move target blocks (Li et al. 2018's target jumps).
    ``batch``: a ``mujoco.batch.Batch`` of ``model`` with ``n_trials`` simulations to reuse (it is
    reset here), e.g. across the conditions of an experiment; by default a new one, persistent or
    not as the module docstring says (either gives the same numbers).
    ``nthread``: the new batch's threads (0: all CPUs; default all CPUs, one inside a sweep's
    processes, :func:`~mjofc.controllers._threads.physics_threads`; the numbers are the same).
    Raises :class:`SimulationDiverged` naming the trial and step when the state becomes
    non-finite (NaN or inf), ``ValueError`` when the policy, the LQG model and the MuJoCo model
    do not match (:func:`check_model_matches`), and
    :class:`~mjofc.controllers.errors.TooLarge` before allocating a run that needs more memory
    than is available.
    """
    internal = lqg if internal is None else internal
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    T = _count("n_trials", n_trials, 1)
    check_model_matches(lqg, model)
    body = Sensorimotor(lqg, model, T, perturbations=perturbations, hand_sites=hand_sites)
    stage = stepping(lqg, model, body)
    L = getattr(policy, "L", None)  # the steps, for the memory estimate before anything is allocated
    steps = n_steps if isinstance(n_steps, (int, np.integer)) else np.shape(L)[0] + 1 if np.ndim(L) == 3 else None
    if steps is not None and steps >= 2:
        check_memory(_bytes_needed(lqg, internal, model, T, int(steps), batch is None,
                                   persistent=stage == mujoco.mjtStage.mjSTAGE_ACC),
                     f"{T} trials of {int(steps)} steps", "run fewer trials or shorter ones")
    est = Estimator(internal, policy, T, limits=command_limits(lqg, model))  # the efference copy: clamped
    if n_steps is None:
        if est.steps is None:
            raise ValueError("n_steps is required for a stationary policy")
        n_steps = est.steps
    N = _count("n_steps", n_steps, 2)
    if est.steps is not None and est.steps < N:
        raise ValueError(f"the policy has gains for {est.steps} time points; n_steps = {N}")
    lin, dt = lqg.lin, lqg.dt
    check_gates(internal, gates, (N - 1) * dt)
    check_perturbations(perturbations, (N - 1) * dt)
    check_jumps(lqg, jumps, (N - 1) * dt, T)
    jump_plan = []
    for jp in jumps:
        blk = lqg.blocks[jp.target]
        delta = np.broadcast_to(np.atleast_1d(np.asarray(jp.delta, float)), (blk.stop - blk.start,))
        mask = np.ones(T, bool) if jp.trials is None else np.asarray(jp.trials, bool)
        jump_plan.append((int(round(jp.time / dt)), jp.target, delta, mask))
    if batch is None:  # a new batch's simulations start at the model's defaults, as after a reset
        batch = mujoco.batch.Batch(model, T, nthread=physics_threads(nthread),
                                   persistent=stage == mujoco.mjtStage.mjSTAGE_ACC)
    elif batch.nsim != T:
        raise ValueError(f"the batch has {batch.nsim} simulations; n_trials = {T}")
    else:
        batch.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
    arrays = PlantArrays(*(batch.bind(k) for k in ("qpos", "qvel", "act", "ctrl", "sensordata", "xfrc_applied")),
                         xipos=batch.bind("xipos") if perturbations else None)
    clock = batch.bind("time")  # MuJoCo resets a simulation whose acceleration blows up: time jumps to 0
    offset = np.zeros(model.nq) if qpos_offset is None else np.asarray(qpos_offset, float)
    if offset.shape not in ((model.nq,), (T, model.nq)) or not np.isfinite(offset).all():
        raise ValueError(f"qpos_offset must be finite with shape ({model.nq},) or ({T}, {model.nq}) "
                         f"(n_trials, nq); got shape {offset.shape}"
                         + ("" if np.isfinite(offset).all() else " with non-finite values"))
    arrays.qpos[:] = lin.qpos0 + offset
    arrays.qvel[:] = lin.qvel0
    arrays.act[:] = lin.act0
    arrays.ctrl[:] = lin.ctrl0
    batch.forward()  # the readings of the first state
    lagged = stage != mujoco.mjtStage.mjSTAGE_ACC  # the readings of x[t] come with step t
    if stage == mujoco.mjtStage.mjSTAGE_VEL:  # after a step: position, velocity of x[t+1]; the rest of x[t]
        readings = np.empty_like(arrays.sdata)
        later = ~np.isin(model.sensor_needstage, _POS_VEL)
        late_rows = np.repeat(later, model.sensor_dim)  # per sensordata row
    else:
        readings = arrays.sdata
    body.start(arrays, rows=N)  # a row per time step: the record of the delay states
    est.reset(rows=N)  # the record of x̂, u and y
    goal = {name: np.tile(est.x1[lqg.blocks[name]], (T, 1)) for name in lqg.target_names}  # true targets

    # Recording buffers are time-major (contiguous rows per step); the (trials, time, ...)
    # results are views of them. x̂, u, y and the delay states are recorded in the rows the
    # estimator and the sensor models compute in (``history``).
    n, m = internal.n, internal.m
    rec = {k: np.empty((N, T, d)) for k, d in (("qpos", model.nq), ("qvel", model.nv), ("act", model.na))}
    rec_g = np.zeros((N, T, model.nu))
    rec_un, rec_ctrl = np.empty((N - 1, T, m)), np.empty((N - 1, T, model.nu))
    rec_goal = {name: np.empty((N, T) + g0.shape[1:]) for name, g0 in goal.items()}
    hand_rows = list(body.hand_pos_rows.values()) + list(body.hand_vel_rows.values())
    sd_lo, sd_hi = (min(r.start for r in hand_rows), max(r.stop for r in hand_rows)) if hand_rows else (0, 0)
    rec_sd = np.empty((N, T, sd_hi - sd_lo))  # the readings that cover the hand paths (views of it)
    pert_out = {site: np.zeros((N - 1, T, 3)) for site in body.force}

    def record(t):  # the state at step t (the readings: record_readings)
        rec["qpos"][t], rec["qvel"][t], rec["act"][t] = arrays.qpos, arrays.qvel, arrays.act
        rec_g[t] = body.g
        for name, gv in goal.items():
            rec_goal[name][t] = gv

    def record_readings(t, sdata):
        rec_sd[t] = sdata[:, sd_lo:sd_hi]

    # small matrix products over 1,000 trials: one BLAS thread is faster, and it leaves the
    # cores to the batch's physics threads instead of spinning beside them
    with one_blas_thread():
        for t in range(N - 1):
            time = t * dt
            for step, name, delta, mask in jump_plan:
                if step == t:
                    goal[name][mask] += delta
                    est.move_target(name, delta, mask)  # the target is seen: the estimate jumps too
            record(t)
            if lagged:  # y[t] from the delay states; s[t] is taken after the step
                y = body.read_out(rng, out=est.y_slot)  # y and u straight into the estimator's row
            else:
                record_readings(t, arrays.sdata)
                y = body.sense(rng, out=est.y_slot)
            u = est.control(t, out=est.u_slot)
            body.act(u, rng, time, out=rec_un[t])
            rec_ctrl[t] = arrays.ctrl
            bad = _bad_command(rec_ctrl[t])
            if bad is not None:
                raise SimulationDiverged(
                    f"the controller diverged in trial {bad} at step {t} (t = {time:.3f} s): its command is "
                    f"non-finite or beyond {MAX_CTRL:g}, which MuJoCo would silently zero; the policy does not "
                    "stabilize this plant (check that L, K and the internal model match it)")
            for site, F in body.force.items():
                pert_out[site][t] = F
            if readings is not arrays.sdata:
                np.copyto(readings, arrays.sdata)  # x[t]'s positions and velocities
            batch.step(stage=stage)
            bad = _first_broken(arrays.qvel, clock, (t + 1) * dt, dt)
            if bad is not None:
                raise SimulationDiverged(
                    f"simulation diverged (non-finite or reset state) in trial {bad} at step {t + 1} "
                    f"(t = {(t + 1) * dt:.3f} s); reduce the perturbation or feedback gains, or the time step")
            if lagged:  # the step computed the sensors of x[t], the state it started from
                if readings is not arrays.sdata:
                    np.copyto(readings, arrays.sdata, where=late_rows)
                body.advance(readings)
                record_readings(t, readings)
            est.update(u, y, t, gate_mask(internal, gates, time))
        record(N - 1)
        if lagged and sd_hi > sd_lo:  # the hand readings of the last state (the other routes' step has them)
            batch.forward(stage=_stage_of(model, np.arange(sd_lo, sd_hi)))
        record_readings(N - 1, arrays.sdata)

    def trials_first(a):  # a (trials, time, ...) view of a time-major buffer, no copy
        return np.swapaxes(a, 0, 1)

    out = {k: trials_first(v) for k, v in rec.items()}
    sd = trials_first(rec_sd)
    prob = getattr(policy, "problem", None)
    QR = (prob.Q[:N], prob.R) if prob is not None and prob.n == lqg.n and prob.N >= N else None
    return ClosedLoopResult(t=np.arange(N) * dt, qpos=out["qpos"], qvel=out["qvel"], act=out["act"],
                            muscle=trials_first(rec_g),
                            delay_states={sm.name: trials_first(z) for sm, z in zip(lqg.sensor_models, body.history)},
                            ctrl=trials_first(rec_ctrl), u=trials_first(est.history[:-1, :, n:n + m]),
                            u_noisy=trials_first(rec_un), xhat=trials_first(est.history[:, :, :n]),
                            y=trials_first(est.history[:-1, :, n + m:]),
                            hand={s: sd[..., sl.start - sd_lo:sl.stop - sd_lo] for s, sl in body.hand_pos_rows.items()},
                            hand_vel={s: sd[..., sl.start - sd_lo:sl.stop - sd_lo] for s, sl in body.hand_vel_rows.items()},
                            perturbation={s: trials_first(a) for s, a in pert_out.items()},
                            targets={k: trials_first(v) for k, v in rec_goal.items()}, lqg=lqg, QR=QR,
                            meta=dict(meta or {}, n_trials=T, n_steps=N, dt=dt))
