"""The two halves of a closed loop, batched over trials, shared by the batched closed loop
(:mod:`mjofc.tasks.sim.closed_loop`, over ``mujoco.batch``) and the dm-control environments
(:mod:`mjofc.tasks.envs.environment`, one trial over a ``Physics``):

* :class:`Sensorimotor` — the body's side: MuJoCo readings → the sensor models (delay, noise)
  → what the controller receives; the neural command → motor noise → muscle stage → ``ctrl``;
  perturbations → ``xfrc_applied``.
* :class:`Estimator` — the controller's side: the policy's gains L, K with its internal model
  (which may differ from the plant, e.g. know no force field); ``u = -L x̂ + l``,
  ``x̂' = x̂ (A - K H)' + u B' + y K'`` with the K columns of gated modalities set to zero.

Every array is (trials, ...). The random draws per step are, in this order: sensor noise (in
:meth:`Sensorimotor.sense`, or :meth:`Sensorimotor.read_out` where the closed loop splits it),
then motor noise (in :meth:`Sensorimotor.act`), so a loop over one trial and a batch of one draw
the same numbers from the same generator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...models.lqg_model import LQGModel
from ...models.naming import body_id, sensor_slice, site_id
# the schedule of a trial (gates, target jumps) and its checks, defined in .perturbations
from .perturbations import Gate, TargetJump, check_gates, check_jumps, check_perturbations

__all__ = ["Gate", "TargetJump", "PlantArrays", "Sensorimotor", "Estimator", "gate_mask", "lqg_state", "command_limits",
           "check_gates", "check_jumps", "check_perturbations"]


@dataclass
class PlantArrays:
    """Live (trials, ...) views of the MuJoCo state and I/O: a batch's bound arrays, or one
    ``MjData``'s arrays with a leading axis of 1."""

    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    ctrl: np.ndarray
    sdata: np.ndarray
    xfrc: np.ndarray
    xipos: np.ndarray | None = None

    @classmethod
    def of_data(cls, data) -> "PlantArrays":
        return cls(*(getattr(data, k)[None] for k in ("qpos", "qvel", "act", "ctrl", "sensordata",
                                                      "xfrc_applied", "xipos")))


def lqg_state(lqg: LQGModel, qpos, qvel, act, muscle, delay_states: dict, targets: dict) -> np.ndarray:
    """The true state in ``lqg``'s coordinates from its parts (any leading axes, e.g. (T, N))."""
    lin, b = lqg.lin, lqg.blocks
    x = np.empty(np.shape(qpos)[:-1] + (lqg.n,))
    x[..., b["qpos"]] = qpos - lin.qpos0
    x[..., b["qvel"]] = qvel - lin.qvel0
    x[..., b["act"]] = act - lin.act0
    if "muscle" in b:
        x[..., b["muscle"]] = muscle
    x[..., b["const"]] = 1.0
    for name, zs in delay_states.items():
        x[..., b[name]] = zs
    for name, gs in targets.items():
        x[..., b[name]] = gs
    return x


def command_limits(lqg: LQGModel, model) -> tuple[np.ndarray, np.ndarray] | None:
    """The bounds (lower, upper) (m,) on the commands u (deviations from ``lqg.lin.ctrl0``) that
    MuJoCo's ``ctrlrange`` imposes — ±inf for an actuator that is not ``ctrllimited`` — or None
    when none is. MuJoCo clamps ``ctrl`` to ``ctrlrange`` before it computes the actuator forces
    (``d.ctrl`` itself is left as written); with a muscle stage, ``ctrl = ctrl0 + β g + (1 - β) u``
    (0 < β ≤ 1) and g is a running average of the commands from 0, so the same bounds on u keep
    ctrl inside them."""
    r = ctrl_range(model)
    return None if r is None else (r[0] - lqg.lin.ctrl0, r[1] - lqg.lin.ctrl0)


def ctrl_range(model) -> tuple[np.ndarray, np.ndarray] | None:
    """MuJoCo's clamp of ``ctrl``: (lower, upper) (nu,) absolute, ±inf for an actuator that is
    not ``ctrllimited``; None when none is."""
    limited = np.asarray(model.actuator_ctrllimited, bool)
    if not limited.any():
        return None
    return (np.where(limited, model.actuator_ctrlrange[:, 0], -np.inf),
            np.where(limited, model.actuator_ctrlrange[:, 1], np.inf))


def _as_slice(rows):
    """Contiguous sensor rows as a slice (a view), else the index array (a gather)."""
    rows = np.asarray(rows)
    if len(rows) and np.array_equal(rows, np.arange(rows[0], rows[0] + len(rows))):
        return slice(int(rows[0]), int(rows[0]) + len(rows))
    return rows


def gate_mask(lqg: LQGModel, gates, time: float) -> np.ndarray | None:
    """(p,) bool: which sensed values reach the controller at ``time`` (None: all of them)."""
    active = [g for g in gates if g.window[0] <= time < g.window[1]]
    if not active:
        return None
    mask = np.ones(lqg.p, bool)
    names = [sm.name for sm in lqg.sensor_models]
    cols = lqg.modality_columns()
    for g in active:
        mask[cols[names.index(g.modality)]] = False
    return mask


class Sensorimotor:
    """The body's side of the loop for ``n_trials`` trials of ``lqg``'s plant.

    Each modality's delay system runs through its sensor model's
    :class:`~mjofc.models.sensors.DelayRunner` on the stacked row [z s] (trials, nz + p), with
    z' written straight into the next row. The rows are preallocated, per modality, and used in
    turn (see :meth:`start`). ``z`` holds views of the current rows.

    :meth:`sense` takes the readings s of the current state, gives y and advances z. Where every
    modality is :attr:`delayed` (y depends on z alone), the closed loop splits it:
    :meth:`read_out` gives y before the plant's step and :meth:`advance` takes s after it."""

    def __init__(self, lqg: LQGModel, model, n_trials: int, *, perturbations=(), hand_sites=None):
        if model.nu != lqg.lin.B.shape[1] or model.nv != lqg.lin.blocks["qvel"].stop - lqg.lin.blocks["qvel"].start:
            raise ValueError(f"MuJoCo model (nu={model.nu}, nv={model.nv}) does not match the LQG model's plant")
        if model.nq != model.nv:
            raise ValueError("the closed loop supports hinge/slide joints only (nq == nv)")
        self.lqg, self.model, self.T, self.dt = lqg, model, int(n_trials), lqg.dt
        sensors = {model.sensor(i).name for i in range(model.nsensor)}
        hand_sites = tuple(hand_sites) if hand_sites is not None else tuple(
            nm for nm in (model.site(i).name for i in range(model.nsite))
            if f"{nm}_pos" in sensors and f"{nm}_vel" in sensors)
        for s in hand_sites:
            site_id(model, s)  # an unknown site is named as a site, with the model's sites
        self.hand_pos_rows = {s: sensor_slice(model, f"{s}_pos") for s in hand_sites}
        self.hand_vel_rows = {s: sensor_slice(model, f"{s}_vel") for s in hand_sites}
        self.perturbations = []
        for pz in perturbations:
            bid = body_id(model, pz.body)
            site_id(model, pz.site)
            if pz.site not in self.hand_pos_rows:
                if f"{pz.site}_pos" not in sensors or f"{pz.site}_vel" not in sensors:
                    raise ValueError(f"perturbation site {pz.site!r} needs framepos/framelinvel sensors named "
                                     f"'{pz.site}_pos' and '{pz.site}_vel' in the MJCF")
                self.hand_pos_rows[pz.site] = sensor_slice(model, f"{pz.site}_pos")
                self.hand_vel_rows[pz.site] = sensor_slice(model, f"{pz.site}_vel")
            self.perturbations.append((pz, bid))
        lin = lqg.lin
        self._read = []  # per modality: its columns of y, MuJoCo sensor rows, s0, the sensor's runner
        for sm, r, cols, sysm in zip(lqg.sensor_models, lqg.sensor_rows, lqg.modality_columns(),
                                     lqg.delay_systems):
            self._read.append((cols, _as_slice(r), lin.s0[r], sm.runner(self.dt, sysm)))
        self.force = {pz.site: np.zeros((self.T, 3)) for pz, _ in self.perturbations}
        self._M = lqg.motor_noise.M(lqg.m)  # the motor-noise matrices, formed once
        self._sigma = lqg.motor_noise.diagonal(self._M)
        self.ctrl_range = ctrl_range(model)  # MuJoCo's clamp of ctrl, made visible

    def start(self, arrays: PlantArrays, rows: int = 2) -> None:
        """Begin trials at the current state: delay states at rest, muscle stage at zero.
        ``rows``: how many [z s] rows to keep, used in turn (2: now and next; the batched closed
        loop keeps one per time step, its record of the delay states, :attr:`history`)."""
        self.arrays, self._n_rows = arrays, max(int(rows), 2)
        self._rows, self._noise, self.z = [], [], []
        for (cols, r, s0r, run), sm in zip(self._read, self.lqg.sensor_models):
            buf = np.zeros((self._n_rows, self.T, run.nz + run.p))  # [z s] per step (s finite before read)
            z = buf[0, :, :run.nz]
            z[:] = sm.start(arrays.sdata[:, r] - s0r, self.dt)
            self._rows.append(buf)
            self._noise.append(np.empty((self.T, run.p)))
            self.z.append(z)
        self._cur = 0
        self.g = np.zeros((self.T, self.model.nu))

    @property
    def history(self) -> list:
        """Per modality, the delay states z of every row, (rows, T, nz)."""
        return [buf[:, :, :z.shape[1]] for buf, z in zip(self._rows, self.z)]

    @property
    def delayed(self) -> bool:
        """Whether every modality's reading y depends on its delay states alone (Fd = 0: a delay
        of at least one step, or a filter chain), not on the current sensor values."""
        return not any(run.current for *_, run in self._read)

    def sense(self, rng: np.random.Generator, out: np.ndarray | None = None) -> np.ndarray:
        """What the controller receives now, y (T, p) (written into ``out`` if given), from the
        current MuJoCo readings (``arrays.sdata``); advances the sensory delay states."""
        self._take(self.arrays.sdata)
        y = self.read_out(rng, out)
        self._advance()
        return y

    def read_out(self, rng: np.random.Generator, out: np.ndarray | None = None) -> np.ndarray:
        """y (T, p) from the current rows (written into ``out`` if given), drawing the sensor
        noise; with :attr:`delayed` modalities, before the current readings are known."""
        y = np.empty((self.T, self.lqg.p)) if out is None else out
        for i, (cols, r, s0r, run) in enumerate(self._read):
            run.read(self._rows[i][self._cur], rng, y[:, cols], self._noise[i])  # the sensor model's own read-out
        return y

    def advance(self, readings: np.ndarray) -> None:
        """Take the MuJoCo readings (T, nsensordata) of the current state and advance the delay
        states (after :meth:`read_out`)."""
        self._take(readings)
        self._advance()

    def _take(self, readings: np.ndarray) -> None:
        for i, (cols, r, s0r, run) in enumerate(self._read):
            np.subtract(readings[:, r], s0r, out=self._rows[i][self._cur, :, run.nz:])

    def _advance(self) -> None:
        cur, nxt = self._cur, (self._cur + 1) % self._n_rows
        for i, (cols, r, s0r, run) in enumerate(self._read):
            self.z[i] = self._rows[i][nxt, :, :run.nz]
            run.advance(self._rows[i][cur], self.z[i])
        self._cur = nxt

    def act(self, u: np.ndarray, rng: np.random.Generator, time: float, out: np.ndarray | None = None) -> np.ndarray:
        """Send commands u (T, m): motor noise, muscle stage, ``ctrl`` — clamped to the actuators'
        ``ctrlrange`` where they are ``ctrllimited``, as MuJoCo clamps it (the noise is added
        before the clamp: the plant saturates the noisy command); perturbations into
        ``xfrc_applied``. Returns the noisy commands (written into ``out`` if given)."""
        lqg, a = self.lqg, self.arrays
        un = lqg.motor_noise.apply(u, rng, self._M, self._sigma)
        if out is not None:
            out[:] = un
            un = out
        if lqg.muscle is not None:
            np.add(lqg.lin.ctrl0, lqg.ctrl_sent(self.g, un), out=a.ctrl)
            self.g = lqg.muscle.apply(self.g, un, self.dt)
        else:
            np.add(lqg.lin.ctrl0, un, out=a.ctrl)
        if self.ctrl_range is not None:
            np.clip(a.ctrl, *self.ctrl_range, out=a.ctrl)
        if self.perturbations:
            a.xfrc[:] = 0.0
            for F in self.force.values():  # the record: the sum of the forces at each site
                F[:] = 0.0
            for pz, bid in self.perturbations:
                gain = pz.gain(time, self.T)
                if gain is None:
                    continue
                pos, vel = a.sdata[:, self.hand_pos_rows[pz.site]], a.sdata[:, self.hand_vel_rows[pz.site]]
                F = pz.force(pos, vel, time) * gain[:, None]
                self.force[pz.site] += F
                a.xfrc[:, bid, :3] += F
                r = pos - a.xipos[:, bid]  # torque about the body's centre of mass: r × F
                a.xfrc[:, bid, 3] += r[:, 1] * F[:, 2] - r[:, 2] * F[:, 1]
                a.xfrc[:, bid, 4] += r[:, 2] * F[:, 0] - r[:, 0] * F[:, 2]
                a.xfrc[:, bid, 5] += r[:, 0] * F[:, 1] - r[:, 1] * F[:, 0]
        return un


class Estimator:
    """The controller's side: x̂ for ``n_trials`` trials, driven by ``policy`` (``.L``, ``.K``,
    optional ``.l``; time-varying (N-1, ...) or stationary 2-D) with ``internal``'s A, B, H.

    The update x̂' = x̂ (A - K H)' + u B' + y K' is one product [x̂ u y] G of the row
    [x̂ u y] (trials, n + m + p) with the stacked gains G = [(A - K H)'; B'; K'] (formed once
    for every step), x̂' written straight into the next row. The rows are preallocated and
    used in turn (see :meth:`reset`). ``xhat`` is a view of the current row; ``u_slot`` and
    ``y_slot`` are its u and y, for the step's command and reading to be written into.

    ``limits`` (lower, upper) (m,) (:func:`command_limits`): the command u is clamped to them,
    so the efference copy the estimator integrates is the command the plant can take (the
    controller knows its actuators' range)."""

    def __init__(self, internal: LQGModel, policy, n_trials: int, limits=None):
        L, K = np.asarray(policy.L), np.asarray(policy.K)
        n, m, p = internal.n, internal.m, internal.p
        if L.shape[-2:] != (m, n) or K.shape[-2:] != (n, p):
            raise ValueError(f"policy gains do not match the model: L {L.shape[-2:]} vs (m, n) = {(m, n)}, "
                             f"K {K.shape[-2:]} vs (n, p) = {(n, p)}")
        for name, G in (("L", L), ("K", K)):
            if not np.isfinite(G).all():
                raise ValueError(f"policy gains {name} contain non-finite values (NaN or inf); "
                                 "solve the policy again or check the problem it was built from")
        A = internal.A
        if A.ndim == 3 and not (L.ndim == 3 and K.ndim == 3 and len(A) == len(L) == len(K)):
            raise ValueError(f"the internal model's time-varying A holds {len(A)} step(s) but the policy's gains "
                             f"L {L.shape} and K {K.shape} do not have one per step; pair a time-varying model "
                             "with the policy solved on it")
        self.internal, self.T = internal, int(n_trials)
        self.K = K
        self.limits = None if limits is None else tuple(np.asarray(b, float) for b in limits)
        self._Lt = np.ascontiguousarray(-np.swapaxes(L, -1, -2))  # u = x̂ @ (-L')
        l = getattr(policy, "l", None)
        if l is not None and not np.isfinite(np.asarray(l, float)).all():
            raise ValueError("policy offsets l contain non-finite values (NaN or inf)")
        self._l = None if l is None or not np.any(l) else np.atleast_2d(np.asarray(l))  # None: no offset
        self._G = self._gains(K)  # (n+m+p, n), or (N-1, n+m+p, n) for time-varying K
        prob = getattr(policy, "problem", None)
        self.x1 = prob.x1 if prob is not None and prob.n == n else internal.x0  # initial estimate
        self.steps = L.shape[0] + 1 if L.ndim == 3 else None
        self.history = np.empty((2, self.T, n + m + p))  # the rows [x̂ u y]
        self.reset()

    def _gains(self, K, t: int | None = None):
        """G = [(A - K H)'; B'; K'] for K (n, p) or a stack (..., n, p); a time-varying A
        (N-1, n, n) or B (N-1, n, m) gives a stack too, or its step ``t``'s G when ``t`` is given."""
        A, B, H = self.internal.A, self.internal.B, self.internal.H  # an LQGModel or Li's EulerModel
        if t is not None:
            A, B = (A[t] if A.ndim == 3 else A), (B[t] if B.ndim == 3 else B)
        AKH = A - K @ H
        if B.ndim == 3 and AKH.ndim == 2:  # a time-varying B alone: the gains of every step
            AKH = np.broadcast_to(AKH, (len(B),) + AKH.shape)
        lead = AKH.shape[:-2]
        Bt = np.swapaxes(B, -1, -2)
        return np.concatenate([np.swapaxes(AKH, -1, -2), np.broadcast_to(Bt, lead + Bt.shape[-2:]),
                               np.swapaxes(np.broadcast_to(K, lead + K.shape[-2:]), -1, -2)], axis=-2)

    def _use_row(self, i: int) -> None:
        n, m = self.internal.n, self.internal.m
        self._cur, row = i, self.history[i]
        self.xhat, self.u_slot, self.y_slot = row[:, :n], row[:, n:n + m], row[:, n + m:]

    def reset(self, rows: int | None = None) -> None:
        """Start again from x̂ = x1 in the first row. ``rows``: how many [x̂ u y] rows to keep
        from now on, used in turn (at first 2: now and next; the batched closed loop keeps one
        per time step, its record of x̂, u and y, :attr:`history`)."""
        if rows is not None:
            self.history = np.empty((max(int(rows), 2),) + self.history.shape[1:])
        self._use_row(0)
        self.xhat[:] = self.x1

    def control(self, t: int, out: np.ndarray | None = None) -> np.ndarray:
        """u (T, m) at step t (written into ``out`` if given), within ``limits``."""
        Lt = self._Lt if self._Lt.ndim == 2 else self._Lt[t]
        u = np.matmul(self.xhat, Lt, out=out)
        if self._l is not None:
            u += self._l[min(t, len(self._l) - 1)]
        if self.limits is not None:
            np.clip(u, *self.limits, out=u)
        return u

    def update(self, u: np.ndarray, y: np.ndarray, t: int, available: np.ndarray | None = None) -> None:
        """x̂ ← x̂ (A - K H)' + u B' + y K'; ``available`` (p,) bool masks gated sensed values."""
        if available is not None and not available.all():
            Kt = self.K if self.K.ndim == 2 else self.K[t]
            G = self._gains(Kt * available[None, :], t)
        else:
            G = self._G if self._G.ndim == 2 else self._G[t]
        row = self.history[self._cur]
        if u is not self.u_slot:
            self.u_slot[:] = u
        if y is not self.y_slot:
            self.y_slot[:] = y
        self._use_row((self._cur + 1) % len(self.history))
        np.matmul(row, G, out=self.xhat)

    def move_target(self, name: str, delta: np.ndarray, trials=None) -> None:
        """The seen target moved: shift the estimate's target block (for ``trials`` mask)."""
        blk = self.internal.blocks[name]
        if trials is None:
            self.xhat[:, blk] += delta
        else:
            self.xhat[trials, blk] += delta
