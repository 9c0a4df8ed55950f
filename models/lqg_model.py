"""Assemble the LQG model of a MuJoCo plant, with named state blocks.

State of the assembled model (each block named in ``LQGModel.blocks``)::

    [ plant  : MuJoCo state deviation (qpos increments nv, qvel nv, act na) from the operating point
      muscle : extra first-order muscle stage (nu), when a paper uses second-order muscles
      const  : the constant 1, carrying the affine part of the dynamics and numeric targets
      <target> : target states (held constant; a target jump is a jump of these states)
      <modality> : the delay states of each sensor model (hard shift or filter chain) ]

    x' = A x + B u + Σ_i ε_i C_i u          (C_i from the motor-noise model)
    y  = H x + ω                            (y: delayed sensor deviations s - s0, modality by modality)

Costs are stated by name through MuJoCo sensors: :meth:`LQGModel.quantity` gives the rows E
with E x = the (absolute) reading of a named sensor (e.g. ``"hand_pos"``) linearized at the
operating point — for the arm this is the hand-site Jacobian — and :meth:`LQGModel.error` the
rows of ``reading - target``. The same object, with a policy, drives the nonlinear plant
(:mod:`mjofc.tasks.sim.closed_loop`).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np

from ..controllers.lqg import LQGProblem, StepMatrices, make_problem
from .linearize import Linearization, check_linearizable, linearize_states, scratch_data, stacked
from .path_senses import delayed_nonlinear_senses, enter_delay_lines
from .naming import sensor_names, sensor_slice
from .sensors import MotorNoise, MuscleStage, SensorModel

__all__ = ["LQGModel", "assemble", "along_path", "linearize_along"]


@dataclass(frozen=True, eq=False)
class LQGModel(StepMatrices):  # n, m, time_varying, A_at, B_at, C_at (A[t], B[t]: along_path)
    A: np.ndarray
    B: np.ndarray
    H: np.ndarray
    C: np.ndarray
    sensor_cov: np.ndarray
    x0: np.ndarray
    blocks: dict
    lin: Linearization
    sensor_models: tuple
    sensor_rows: tuple
    delay_systems: tuple
    muscle: MuscleStage | None
    motor_noise: MotorNoise
    sensor_index: dict
    dt: float
    target_names: tuple = ()
    state_labels: tuple = ()
    ctrl_weights: np.ndarray | None = None  # β of the muscle stage's ctrl (MuscleStage.ctrl_weights)

    def ctrl_sent(self, g, u):
        """The ctrl deviation held over a step from the muscle stage's state g and the command u
        (MuscleStage.ctrl); u itself without a muscle stage."""
        return u if self.muscle is None else self.muscle.ctrl(g, u, self.ctrl_weights)

    @property
    def p(self) -> int:
        return self.H.shape[0]

    def modality_columns(self) -> list[slice]:
        """Column ranges of K (rows of y) by modality."""
        out, i = [], 0
        for sm in self.sensor_models:
            out.append(slice(i, i + sm.p))
            i += sm.p
        return out

    def quantity(self, name: str | dict, components: Sequence[int] | None = None) -> np.ndarray:
        """Rows E (k, n) with E x = the linearized absolute reading of sensor ``name``.

        ``name`` may be a dict {sensor: coefficient} for a combination (e.g. the one-cursor
        position ``{"left_hand_pos": 0.5, "right_hand_pos": 0.5}``); ``components`` selects
        entries of the reading (e.g. [0, 1] for x and y of a ``framepos``).
        """
        return self._reading_rows(self._terms(name, components), self.lin)

    def _terms(self, name, components) -> list:
        """[(coefficient, sensor rows)] of ``name`` (a sensor or {sensor: coefficient}), checked."""
        if not isinstance(name, (str, dict)):
            raise TypeError(f"name must be a sensor name or a dict {{sensor: coefficient}}; got {name!r}")
        terms = {name: 1.0} if isinstance(name, str) else dict(name)
        out = []
        for sname, coef in terms.items():
            if sname not in self.sensor_index:
                raise ValueError(f"unknown sensor {sname!r}; sensors in this model: {', '.join(self.sensor_index)}")
            if isinstance(coef, (bool, np.bool_)) or not isinstance(coef, numbers.Real) or not np.isfinite(coef):
                raise ValueError(f"the coefficient of sensor {sname!r} must be a finite number; got {coef!r}")
            rows = self.sensor_index[sname]
            if components is not None:
                k = len(rows)
                comps = [components] if isinstance(components, (int, np.integer)) else list(components)
                if not all(isinstance(j, (int, np.integer)) and not isinstance(j, (bool, np.bool_)) and -k <= j < k
                           for j in comps):
                    raise ValueError(f"components of sensor {sname!r} must be indices 0 to {k - 1} (it reads {k} "
                                     f"value{'s' if k != 1 else ''}); got {components!r}")
                rows = rows[comps]
            out.append((float(coef), rows))
        return out

    def _reading_rows(self, terms, lin: Linearization, x_at=None) -> np.ndarray:
        """E with E x = Σ coef · reading, the readings linearized by ``lin`` about the state
        ``x_at`` of this model (default: its operating point, where the deviation is 0)."""
        P, c = self.blocks["plant"], self.blocks["const"].start
        M = self.blocks.get("muscle")
        E = np.zeros((len(terms[0][1]), self.n))
        for coef, rows in terms:
            Ek = np.zeros((len(rows), self.n))
            Ek[:, P] = lin.C[rows]
            Ek[:, c] = lin.s0[rows]
            if M is not None:
                Ek[:, M] = lin.D[rows]
            if x_at is not None:  # s ≈ s̄ + C (x - x̄) + D (g - ḡ): the affine part through the constant
                Ek[:, c] -= lin.C[rows] @ x_at[P] + (lin.D[rows] @ x_at[M] if M is not None else 0.0)
            E += coef * Ek
        return E

    def error(self, name, target, components=None) -> np.ndarray:
        """Rows of ``reading(name) - target``: ``target`` is a number or vector (through the
        constant state) or the name of a target block of the model (its states)."""
        E = self.quantity(name, components)
        if isinstance(target, str):
            if target not in self.target_names:
                raise ValueError(f"unknown target block {target!r}; target blocks: {', '.join(self.target_names) or 'none'}")
            blk = self.blocks[target]
            if blk.stop - blk.start != E.shape[0]:
                raise ValueError(f"target block {target!r} has {blk.stop - blk.start} states; the reading has {E.shape[0]}")
            E[:, blk] -= np.eye(E.shape[0])
        else:
            t = _finite(f"target of {name!r}", target)
            if t.shape not in ((), (1,), (E.shape[0],)):
                raise ValueError(f"target of {name!r} must be a number, {E.shape[0]} numbers (one per component "
                                 f"read) or a target block name; got shape {t.shape}")
            E[:, self.blocks["const"].start] -= np.broadcast_to(t, (E.shape[0],))
        return E

    def initial_state(self, **targets) -> np.ndarray:
        """x0 with target blocks set, e.g. ``initial_state(target=[0.1, 0.5])``."""
        x = self.x0.copy()
        for name, value in targets.items():
            if name not in self.target_names:
                raise ValueError(f"unknown target block {name!r}; target blocks: {', '.join(self.target_names) or 'none'}")
            blk = self.blocks[name]
            v = _finite(f"initial_state {name}", value)
            if v.shape not in ((), (1,), (blk.stop - blk.start,)):
                raise ValueError(f"initial_state {name} must be a number or {blk.stop - blk.start} numbers (the "
                                 f"size of target block {name!r}); got shape {v.shape}")
            x[blk] = v
        return x

    def problem(self, Q, R, *, x1=None, S1=None, process_cov=None, internal_cov=None) -> LQGProblem:
        """The :func:`mjofc.controllers.lqg.solve_finite_horizon` problem of this model."""
        x1 = self.x0 if x1 is None else x1
        S1 = np.zeros((self.n, self.n)) if S1 is None else S1
        return make_problem(self.A, self.B, self.H, Q, R, x1, S1, C=self.C if self.C.ndim == 4 else tuple(self.C),
                            sensor_cov=self.sensor_cov, process_cov=process_cov,
                            internal_cov=internal_cov)


def _finite(what: str, value) -> np.ndarray:
    """``value`` as a finite float array, else an error naming ``what``."""
    try:
        v = np.asarray(value, float)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be numeric; got {value!r}") from None
    if not np.isfinite(v).all():
        raise ValueError(f"{what} must be finite; got {v.tolist()}")
    return v


def assemble(model: mujoco.MjModel, lin: Linearization, sensors: SensorModel | Sequence[SensorModel], *,
             muscle: MuscleStage | None = None, motor_noise: MotorNoise = MotorNoise(),
             targets: dict | None = None) -> LQGModel:
    """Build the LQG model: plant (from ``lin``), optional muscle stage, constant, target blocks
    (``targets={"target": dim}``), sensor delays."""
    sensors = (sensors,) if isinstance(sensors, SensorModel) else tuple(sensors)
    if not sensors:
        raise ValueError("at least one sensor model is needed")
    for sm in sensors:
        if not isinstance(sm, SensorModel):
            raise TypeError(f"sensors must be SensorModel objects, e.g. SensorModel(('q_shoulder',), [0.01]); "
                            f"got {sm!r}")
    if not isinstance(lin, Linearization):
        raise TypeError(f"lin must be a Linearization (from linearize(model, ...)); got {type(lin).__name__}")
    if muscle is not None and not isinstance(muscle, MuscleStage):
        raise TypeError(f"muscle must be a MuscleStage or None; got {muscle!r}")
    if not isinstance(motor_noise, MotorNoise):
        raise TypeError(f"motor_noise must be a MotorNoise; got {motor_noise!r}")
    want = {"state size (2nv + na)": (lin.nx, 2 * model.nv + model.na), "controls (nu)": (lin.B.shape[1], model.nu),
            "sensor readings (nsensordata)": (lin.C.shape[0], model.nsensordata)}
    bad = [f"{what} {got} vs {need}" for what, (got, need) in want.items() if got != need]
    if bad:
        raise ValueError(f"the linearization does not match the model: {'; '.join(bad)} (linearization vs model); "
                         "pass linearize(model, ...) of this same model")
    dt = lin.dt
    nx, nu = lin.nx, lin.B.shape[1]
    index = {}
    for nm in sensor_names(model):
        sl = sensor_slice(model, nm)
        index[nm] = np.arange(sl.start, sl.stop)
    blocks, n = {"plant": slice(0, nx)}, nx
    for key, size in (("qpos", lin.blocks["qpos"]), ("qvel", lin.blocks["qvel"]), ("act", lin.blocks["act"])):
        blocks[key] = size
    if muscle is not None:
        blocks["muscle"] = slice(n, n + nu)
        n += nu
    blocks["const"] = slice(n, n + 1)
    n += 1
    targets = dict(targets or {})
    for name, dim in targets.items():
        if name in blocks or not (isinstance(dim, (int, np.integer)) and dim >= 1):
            raise ValueError(f"target block {name!r} needs a new name and a positive dimension; got {dim!r}")
        blocks[name] = slice(n, n + int(dim))
        n += int(dim)
    rows, systems = [], []
    for sm in sensors:
        r = []
        for nm in sm.sensors:
            if nm not in index:
                raise ValueError(f"unknown sensor {nm!r} in sensor model {sm.name!r}; sensors in this "
                                 f"model: {', '.join(index)}")
            r.extend(index[nm])
        r = np.asarray(r, int)
        if len(r) != sm.p:
            raise ValueError(f"sensor model {sm.name!r} reads {len(r)} values from {sm.sensors} but gives "
                             f"{sm.p} noise s.d.; give one s.d. per sensed scalar")
        if muscle is None and np.any(np.abs(lin.D[r]) > 1e-9):
            raise ValueError(f"sensors {sm.sensors} depend directly on ctrl; add a muscle stage so that "
                             "ctrl is part of the state")
        sysm = sm.delay_system(dt)
        if sm.name in blocks:
            raise ValueError(f"sensor model name {sm.name!r} clashes with a state block; rename it")
        blocks[sm.name] = slice(n, n + sysm[0].shape[0])
        n += sysm[0].shape[0]
        rows.append(r)
        systems.append(sysm)
    A = np.zeros((n, n))
    B = np.zeros((n, nu))
    P, c = blocks["plant"], blocks["const"]
    A[P, P] = lin.A
    A[P, c] = lin.c[:, None]
    A[c, c] = 1.0
    for name in targets:
        A[blocks[name], blocks[name]] = np.eye(targets[name])
    beta = None
    if muscle is not None:  # ctrl = β g + (1 - β) u (β = 1: the stage's state held)
        M, a, beta = blocks["muscle"], muscle.a(dt), muscle.ctrl_weights(model, dt)
        A[P, M] = lin.B * beta
        A[M, M] = a * np.eye(nu)
        B[M] = (1 - a) * np.eye(nu)
        B[P] = lin.B * (1 - beta)
    else:
        B[P] = lin.B
    p = sum(sm.p for sm in sensors)
    H = np.zeros((p, n))
    i = 0
    for sm, r, (Ad, Bd, Hd, Fd) in zip(sensors, rows, systems):
        S = np.zeros((sm.p, n))  # sensed deviation s - s0 as a function of the state
        S[:, P] = lin.C[r]
        if muscle is not None:
            S[:, blocks["muscle"]] = lin.D[r]
        Z = blocks[sm.name]
        A[Z, :] += Bd @ S
        A[Z, Z] += Ad
        H[i:i + sm.p] = Fd @ S
        H[i:i + sm.p, Z] = Hd
        i += sm.p
    x0 = np.zeros(n)
    x0[c] = 1.0
    joints = [model.joint(i).name for i in range(model.njnt)]
    acts = [model.actuator(i).name for i in range(model.nu)]
    labels = [f"q_{j}" for j in joints] + [f"dq_{j}" for j in joints] + [f"act_{a}" for a in acts[:model.na]]
    if muscle is not None:
        labels += [f"muscle_{a}" for a in acts]
    labels.append("const")
    for name, dim in targets.items():
        labels += [f"{name}_{i}" for i in range(dim)]
    for sm, (Ad, *_rest) in zip(sensors, systems):
        labels += [f"{sm.name}_z{i}" for i in range(Ad.shape[0])]
    if len(labels) != n:  # e.g. multi-dof joints: fall back to indices
        labels = [f"x{i}" for i in range(n)]
    sensor_cov = np.zeros((p, p))
    i = 0
    for sm in sensors:
        sensor_cov[i:i + sm.p, i:i + sm.p] = sm.sensor_cov
        i += sm.p
    return LQGModel(A=A, B=B, H=H, C=motor_noise.C(B), sensor_cov=sensor_cov, x0=x0, blocks=blocks,
                    lin=lin, sensor_models=sensors, sensor_rows=tuple(rows), delay_systems=tuple(systems),
                    muscle=muscle, motor_noise=motor_noise, sensor_index=index, dt=dt,
                    target_names=tuple(targets), state_labels=tuple(labels), ctrl_weights=beta)


def along_path(lqg: LQGModel, model: mujoco.MjModel, x_path, u_path, *, lins=None) -> LQGModel:
    """``lqg`` with A re-linearized along a nominal path: A[t] (N-1, n, n).

    ``x_path`` (N, n): the nominal states in ``lqg``'s coordinates (e.g. a policy's noise-free
    mean path ``x_mean``); ``u_path`` (N-1, m): the nominal commands (u = -L x + l on that
    path). At each step the plant is linearized (``mjd_transitionFD``) at the MuJoCo state and
    command of the path, x̄[t] and ū[t], and written in the fixed coordinates of ``lqg`` (its
    operating point ``lqg.lin`` stays the origin, so the runtime and the costs are unchanged)::

        x[t+1] ≈ f(x̄, ū) + A_t (x - x̄) + B_t (u - ū)
               = A_t x + B_t u + [x̄ + c_t - A_t x̄ - B_t ū]     (c_t = f(x̄, ū) - x̄)

    the bracket carried by the constant state. This is the linearization step of iterative LQG
    (Todorov & Li 2005); solving the new model and repeating with its mean path iterates it.
    A varies, and so does B (ctrl to activation) where the plant's command gain depends on its
    state — MuJoCo's muscle activation, whose time constant depends on the excitation and the
    activation — with the control-dependent noise C[t] = B[t] M_i of the motor noise
    (:class:`~mjofc.models.sensors.MotorNoise`). With a muscle stage the command gain is a column
    of A. The sensed quantities must be linear in the state along the path (joint angles,
    velocities; the actuators' forces of a linear actuator), or be read through a delay line
    (their rows are then a column of A too); otherwise ``ValueError`` names them. ``lins``:
    the linearizations of :func:`linearize_along` for this path, when already made.
    """
    if not isinstance(lqg, LQGModel):
        raise TypeError(f"lqg must be an LQGModel (from assemble); got {type(lqg).__name__}")
    if lqg.time_varying:  # only the stationary structure is reused
        lqg = dataclasses.replace(lqg, A=lqg.A_at(0), B=lqg.B_at(0), C=lqg.C_at(0))
    lin0 = lqg.lin
    if model.nq != model.nv:
        raise ValueError("along_path supports hinge/slide joints only (nq == nv)")
    x_path, u_path = np.asarray(x_path, float), np.asarray(u_path, float)
    N = x_path.shape[0]
    if x_path.ndim != 2 or x_path.shape[1] != lqg.n or N < 2:
        raise ValueError(f"x_path must have shape (N, n) = (N, {lqg.n}) with N >= 2; got {x_path.shape}")
    if u_path.shape != (N - 1, lqg.m):
        raise ValueError(f"u_path must have shape (N-1, m) = {(N - 1, lqg.m)}; got {u_path.shape}")
    if not (np.isfinite(x_path).all() and np.isfinite(u_path).all()):
        raise ValueError("x_path and u_path must be finite (a diverged mean path cannot be linearized along)")
    b, P, c = lqg.blocks, lqg.blocks["plant"], lqg.blocks["const"]
    rows = np.concatenate(lqg.sensor_rows)
    B_plant = lin0.B if lqg.muscle is not None else lqg.B[P]
    tol = 1e-6
    if lins is None:
        lins = linearize_along(lqg, model, x_path, u_path)
    if len(lins) < N - 1:
        raise ValueError(f"lins must hold a linearization for each of the N-1 = {N - 1} steps; got {len(lins)}")
    # the checks and the assembly for all steps at once (stacks over t)
    T = N - 1
    lins = lins[:T]
    LA, LB = stacked(lins, "A"), stacked(lins, "B")
    dB = np.abs(LB - B_plant)
    bad = (dB > tol * max(1.0, np.abs(B_plant).max()) + 1e-5 * np.abs(B_plant)).any(axis=(1, 2))
    dC = np.abs(stacked(lins, "C")[:, rows] - lin0.C[rows]).max(axis=2)
    if lqg.muscle is not None:  # the sensed part that depends on ctrl (the muscle state)
        dC = np.maximum(dC, np.abs(stacked(lins, "D")[:, rows] - lin0.D[rows]).max(axis=2))
    moved = dC > tol * max(1.0, np.abs(lin0.C[rows]).max())  # (T, rows): a reading's gain changes
    delayed = delayed_nonlinear_senses(lqg, moved)
    A = np.repeat(lqg.A[None], T, axis=0)
    A[:, P, P] = LA
    enter_delay_lines(A, lqg, delayed, lins, x_path)
    Bt, Ct = lqg.B, lqg.C
    direct = 1.0  # the part of u that reaches ctrl within its step (1 - β with a muscle stage)
    if lqg.muscle is not None:
        A[:, P, b["muscle"]] = LB * lqg.ctrl_weights
        direct = 1 - lqg.ctrl_weights
    if bad.any() and np.any(direct != 0.0):  # the command gain changes along the path: B[t], C[t]
        Bt = np.repeat(lqg.B[None], T, axis=0)
        Bt[:, P] = LB * direct
        Ct = lqg.motor_noise.C(Bt)
    dx, du = x_path[:T, P], _commands(lqg, x_path[:T], u_path)
    A[:, P, c] = (dx + stacked(lins, "c") - (LA @ dx[:, :, None])[:, :, 0] - (LB @ du[:, :, None])[:, :, 0])[:, :, None]
    return dataclasses.replace(lqg, A=A, B=Bt, C=Ct)


def _commands(lqg: LQGModel, x_path: np.ndarray, u_path) -> np.ndarray:
    """The ctrl deviations sent at the states of ``x_path`` (T, n) with the commands ``u_path``
    (zero past its end): (T, m), :meth:`LQGModel.ctrl_sent`."""
    out = np.zeros((len(x_path), lqg.m))
    if u_path is not None:
        u = np.asarray(u_path, float)[:len(x_path)]
        out[:len(u)] = u
    if lqg.muscle is not None:
        return lqg.ctrl_sent(x_path[:, lqg.blocks["muscle"]], out)
    return out


def linearize_along(lqg: LQGModel, model: mujoco.MjModel, x_path, u_path=None):
    """``model`` linearized (:func:`~mjofc.models.linearize.linearize`) at the MuJoCo state and
    command of each state of ``x_path`` (N, n) in ``lqg``'s coordinates (deviations from
    ``lqg.lin``); the command as in :func:`along_path`. One
    :class:`~mjofc.models.linearize.Linearizations` for :func:`along_path` and
    :func:`quantity_along_path` of the same path, so that each state is linearized once."""
    lin0, b = lqg.lin, lqg.blocks
    x_path = np.asarray(x_path, float)
    if x_path.ndim != 2 or x_path.shape[1] != lqg.n or not np.isfinite(x_path).all():
        raise ValueError(f"x_path must be finite with shape (N, n) = (N, {lqg.n}); got {x_path.shape}")
    if (model.nq, model.nv, model.na, model.nu) != (lin0.qpos0.size, lin0.qvel0.size, lin0.act0.size, lin0.ctrl0.size):
        raise ValueError("model is not the model lqg was assembled from (its sizes differ)")
    check_linearizable(model)
    ctrl = lin0.ctrl0 + _commands(lqg, x_path, u_path)
    if not np.isfinite(ctrl).all():
        raise ValueError("u_path must be finite (the commands along the path)")
    return linearize_states(model, scratch_data(model), lin0.qpos0 + x_path[:, b["qpos"]],
                            lin0.qvel0 + x_path[:, b["qvel"]], lin0.act0 + x_path[:, b["act"]], ctrl)
