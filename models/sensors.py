"""Sensor, muscle and motor-noise models: each is one object used twice.

* in the linear model, it adds its states and noise terms (:meth:`augment`, :meth:`C`);
* at run time on the MuJoCo plant, it processes the real signals with the *same* matrices
  (:meth:`start`, :meth:`observe`, :meth:`apply`), batched over trials (arrays (trials, ...)).

Sensory delay (one model per modality):

* ``delay_steps = d``: the hard d-step shift of Todorov & Jordan 2002 Suppl. §1 (the reading
  used is s[t-d]);
* ``filter_taus = (τ, ...)``: a chain of first-order low-pass filters, each stage
  z_j' = a_j z_j + (1 - a_j) z_{j-1} with a_j = exp(-Δt/τ_j) (exact discretization), the reading
  being the last stage: Diedrichsen 2007 eq S3 (4 × 15 ms), Li et al. 2018 eq 2.3 (one filter,
  100 ms vision / 50 ms proprioception).

Both are linear systems z' = Ad z + Bd s, y = Hd z + Fd s + ω driven by the sensed quantities s.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

from ..controllers.delay import shift_register

__all__ = ["SensorModel", "MuscleStage", "MotorNoise"]


@dataclass(frozen=True)
class SensorModel:
    """One sensory modality: MuJoCo sensors ``sensors`` (a tuple of names), noise s.d. per sensed
    scalar, and its delay (``delay_steps`` or ``filter_taus``, not both; one number for
    ``filter_taus`` is one stage). Checked on construction."""

    sensors: tuple
    noise_sd: tuple
    delay_steps: int = 0
    filter_taus: tuple = ()
    name: str = "sensors"

    def __post_init__(self):
        what = f"SensorModel {self.name!r}"
        if not isinstance(self.name, str):
            raise TypeError(f"SensorModel name must be a str; got {self.name!r}")
        if isinstance(self.sensors, str):
            raise TypeError(f"{what}: sensors must be a tuple of sensor names; got the string {self.sensors!r} "
                            f"(write ({self.sensors!r},) for one sensor)")
        try:
            sensors = tuple(self.sensors)
        except TypeError:
            raise TypeError(f"{what}: sensors must be a tuple of sensor names; got {self.sensors!r}") from None
        if not all(isinstance(nm, str) for nm in sensors):
            raise TypeError(f"{what}: sensors must be sensor names (str); got {sensors!r}")
        object.__setattr__(self, "sensors", sensors)
        object.__setattr__(self, "noise_sd", _reals(what, "noise_sd", self.noise_sd))
        object.__setattr__(self, "filter_taus", _reals(what, "filter_taus", self.filter_taus))  # a number: one stage
        if isinstance(self.delay_steps, (bool, np.bool_)) or not isinstance(self.delay_steps, (int, np.integer)):
            raise TypeError(f"{what}: delay_steps must be a non-negative integer (time steps); "
                            f"got {self.delay_steps!r}")
        if self.delay_steps < 0:
            raise ValueError(f"{what}: delay_steps must be a non-negative integer; got {self.delay_steps!r}")
        if self.delay_steps and self.filter_taus:
            raise ValueError(f"{what}: a sensor model has either delay_steps or filter_taus, not both")
        if any(not (0 < t < np.inf) for t in self.filter_taus):
            raise ValueError(f"{what}: filter time constants (filter_taus) must be finite and > 0 s; "
                             f"got {self.filter_taus}")
        if any(not (0 <= v < np.inf) for v in self.noise_sd):
            raise ValueError(f"{what}: sensor noise s.d. (noise_sd) must be finite and >= 0; got {self.noise_sd}")
        object.__setattr__(self, "_sd", np.asarray(self.noise_sd, float))

    @property
    def p(self) -> int:
        return len(self.noise_sd)

    @property
    def sensor_cov(self) -> np.ndarray:
        return np.diag(np.square(self.noise_sd))

    def delay_system(self, dt: float):
        """(Ad (nz, nz), Bd (nz, p), Hd (p, nz), Fd (p, p)): z' = Ad z + Bd s; y = Hd z + Fd s."""
        p = self.p
        if self.filter_taus:
            k = len(self.filter_taus)
            a = np.exp(-dt / np.asarray(self.filter_taus))
            Ad = np.zeros((k * p, k * p))
            Bd = np.zeros((k * p, p))
            for j in range(k):
                blk = slice(j * p, (j + 1) * p)
                Ad[blk, blk] = a[j] * np.eye(p)
                if j == 0:
                    Bd[blk] = (1 - a[j]) * np.eye(p)
                else:
                    Ad[blk, (j - 1) * p: j * p] = (1 - a[j]) * np.eye(p)
            Hd = np.zeros((p, k * p))
            Hd[:, (k - 1) * p:] = np.eye(p)
            return Ad, Bd, Hd, np.zeros((p, p))
        Ad, Bd, Hd = shift_register(p, self.delay_steps)  # T&J Suppl. §1, as in the solver's augmentation
        Fd = np.eye(p) if self.delay_steps == 0 else np.zeros((p, p))
        return Ad, Bd, Hd, Fd

    def n_states(self, dt: float) -> int:
        return self.delay_system(dt)[0].shape[0]

    # --- run time -----------------------------------------------------------------------
    def start(self, s: np.ndarray, dt: float) -> np.ndarray:
        """Delay states (trials, nz) of a plant that has been at rest reading ``s`` (trials, p)."""
        Ad, Bd, Hd, Fd = self.delay_system(dt)
        nz = Ad.shape[0]
        if nz == 0:
            return np.zeros((s.shape[0], 0))
        z_ss = np.linalg.solve(np.eye(nz) - Ad, Bd)  # steady state per unit reading
        return s @ z_ss.T

    def observe(self, z: np.ndarray, s: np.ndarray, rng: np.random.Generator, dt: float,
                system=None):
        """The noisy delayed reading y (trials, p) and the next delay state, from readings s
        (one step of :meth:`runner`, which the closed loop uses in place)."""
        run = self.runner(dt, system)
        row = np.hstack([z, s])
        y = np.empty((z.shape[0], self.p))
        z_next = np.empty_like(z)
        run.step(row, rng, y, z_next)
        return y, z_next

    def runner(self, dt: float, system=None) -> "DelayRunner":
        """The run-time form of this sensor's delay system and noise (see :class:`DelayRunner`)."""
        return DelayRunner(system or self.delay_system(dt), self.noise_sd)


def _reals(what: str, arg: str, value) -> tuple:
    """``value`` (a number or a sequence of numbers) as a tuple of floats, else a TypeError."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise TypeError(f"{what}: {arg} must be numbers; got {value!r}")
    try:
        return tuple(float(v) for v in np.ravel(np.asarray(value, float)))
    except (TypeError, ValueError):
        raise TypeError(f"{what}: {arg} must be numbers; got {value!r}") from None


class _RowProduct:
    """``out = x @ D`` for rows x (trials, k); a copy of columns where D is a block of the
    identity, x @ D = x[:, i:i + j] (a hard delay's shift and its read-out, a filter chain's
    read-out)."""

    def __init__(self, D: np.ndarray):
        self.D, self.shape = np.ascontiguousarray(D), D.shape
        k, j = D.shape
        self.cols = next((slice(i, i + j) for i in range(k - j + 1) if np.array_equal(D, np.eye(k, j, -i))), None)

    def __call__(self, x: np.ndarray, out: np.ndarray) -> None:
        if self.cols is None:
            np.matmul(x, self.D, out=out)
        else:
            np.copyto(out, x[:, self.cols])


class DelayRunner:
    """A sensor's delay system z' = Ad z + Bd s, y = Hd z + Fd s + noise, run on stacked rows
    [z s] (trials, nz + p) as two products, y = [z s] Dy and z' = [z s] Dz, written into given
    arrays (no temporaries in the closed loop's hot loop).

    :meth:`step` is :meth:`read` then :meth:`advance`. Where Fd = 0 (a delay of at least one
    step, or a filter chain) the reading y depends on z alone (``current`` is False): the
    closed loop reads y out before the plant's step and writes s into the row after it, when
    MuJoCo's step has computed the sensors of the state it started from."""

    def __init__(self, system, noise_sd):
        Ad, Bd, Hd, Fd = system
        self.Dy = _RowProduct(np.vstack([Hd.T, Fd.T]))
        self.Dz = _RowProduct(np.vstack([Ad.T, Bd.T]))
        self.nz, self.p = Ad.shape[0], Hd.shape[0]
        self.sd = np.asarray(noise_sd, float) if any(noise_sd) else None
        self.current = bool(np.any(Fd))  # y reads the current s, not only the delay states

    def read(self, row: np.ndarray, rng: np.random.Generator, y: np.ndarray, noise: np.ndarray | None = None) -> None:
        """The noisy reading y = [z s] Dy + noise into ``y`` (trials, p); ``noise``: optional
        (trials, p) scratch. The s part of ``row`` must be finite (it is multiplied by zero
        where ``current`` is False)."""
        self.Dy(row, out=y)
        if self.sd is not None:
            noise = np.empty(y.shape) if noise is None else noise
            rng.standard_normal(out=noise)
            noise *= self.sd
            y += noise

    def advance(self, row: np.ndarray, z_next: np.ndarray) -> None:
        """The next delay state z' = [z s] Dz into ``z_next`` (trials, nz)."""
        self.Dz(row, out=z_next)

    def step(self, row: np.ndarray, rng: np.random.Generator, y: np.ndarray, z_next: np.ndarray,
             noise: np.ndarray | None = None) -> None:
        """From ``row`` = [z s] write the noisy reading into ``y`` (trials, p) and the next
        delay state into ``z_next`` (trials, nz); ``noise``: optional (trials, p) scratch."""
        self.read(row, rng, y, noise)
        self.advance(row, z_next)


HOLDS = ("held", "exact")  # MuscleStage holds


@dataclass(frozen=True)
class MuscleStage:
    """An extra first-order muscle stage between the neural command u and MuJoCo's ``ctrl``:
    g' = a g + (1 - a) u, a = exp(-Δt/τ). With MuJoCo's own first-order actuator filter this
    makes the second-order muscle of Todorov & Jordan 2002 (τ1 = τ2 = 40 ms) and Diedrichsen
    2007 (eq S2), with unit DC gain (u in N or N·m).

    What ``ctrl`` holds over a step (``hold``):

    * ``"held"``: ctrl = ctrl0 + g, the stage's state at the step's start: the printed discrete
      chain of the papers (Diedrichsen 2007 eq S2 at Δt = 10 ms). It lags the continuous
      cascade by about half a step, so the model changes with Δt at first order;
    * ``"exact"``: ctrl = ctrl0 + β g + (1 - β) u, the constant that brings MuJoCo's
      ``filterexact`` actuator (time constant τ2) to the force the continuous cascade
      g' = (u - g)/τ, f' = (g - f)/τ2 reaches at the step's end, u held over the step (the
      exact zero-order-hold discretization): β = c/(1 - a2), a2 = exp(-Δt/τ2),
      c = (a - a2) τ/(τ - τ2) (c = (Δt/τ) e^{-Δt/τ} when τ = τ2). Needs ``filterexact``
      actuators (:meth:`ctrl_weights`).
    """

    tau: float = 0.04
    hold: str = "held"

    def __post_init__(self):
        if isinstance(self.tau, (bool, np.bool_)) or not isinstance(self.tau, numbers.Real):
            raise TypeError(f"MuscleStage tau must be a real number (s); got {self.tau!r}")
        if not 0 < self.tau < np.inf:
            raise ValueError(f"MuscleStage: muscle time constant tau must be finite and > 0 s; got {self.tau}")
        if self.hold not in HOLDS:
            raise ValueError(f"MuscleStage hold must be one of {HOLDS}; got {self.hold!r}")

    def a(self, dt: float) -> float:
        return float(np.exp(-dt / self.tau))

    def apply(self, g: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        a = self.a(dt)
        return a * g + (1 - a) * u

    def ctrl_weights(self, model, dt: float) -> np.ndarray:
        """β (nu,): ctrl = ctrl0 + β g + (1 - β) u (see the class docstring); ones when
        ``hold="held"``. For ``"exact"`` every actuator must have MuJoCo's ``filterexact``
        dynamics (its time constant dynprm[0] is τ2); else a ValueError naming the actuator."""
        import mujoco

        if self.hold == "held":
            return np.ones(model.nu)
        beta = np.empty(model.nu)
        for j in range(model.nu):
            if model.actuator_dyntype[j] != mujoco.mjtDyn.mjDYN_FILTEREXACT:
                raise ValueError(f"MuscleStage(hold='exact') needs filterexact actuators; actuator "
                                 f"{model.actuator(j).name!r} has dyntype "
                                 f"{mujoco.mjtDyn(model.actuator_dyntype[j]).name[6:].lower()}: use hold='held'")
            tau2 = float(model.actuator_dynprm[j, 0])
            a, a2 = self.a(dt), float(np.exp(-dt / tau2))
            if abs(self.tau - tau2) <= 1e-9 * self.tau:
                c = dt / self.tau * a
            else:
                c = (a - a2) * self.tau / (self.tau - tau2)
            beta[j] = c / (1 - a2)
        return beta

    def ctrl(self, g: np.ndarray, u: np.ndarray, beta: np.ndarray) -> np.ndarray:
        """The ctrl deviation held over a step from the stage's state g and the command u
        (..., nu): β g + (1 - β) u (:meth:`ctrl_weights`)."""
        return g if self.hold == "held" else beta * g + (1 - beta) * u


KINDS = ("independent", "circular")  # MotorNoise kinds


@dataclass(frozen=True)
class MotorNoise:
    """Signal-dependent motor noise u + Σ_i ε_i M_i u (Todorov & Jordan 2002 Suppl. §2).

    ``kind="independent"``: M_i = σ e_i e_i' (each actuator its own noise, e.g. the pole's 50 %);
    ``"circular"``: M_1 = σ I, M_2 = σ [0 1; -1 0] (2-D circular noise, two actuators);
    ``matrices``: explicit m×m M_i.
    """

    sigma: float = 0.0
    kind: str = "independent"
    matrices: tuple = field(default=())

    def __post_init__(self):
        if isinstance(self.sigma, (bool, np.bool_)) or not isinstance(self.sigma, numbers.Real):
            raise TypeError(f"MotorNoise sigma must be a real number (a fraction of the command); got {self.sigma!r}")
        if not 0 <= self.sigma < np.inf:
            raise ValueError(f"MotorNoise sigma must be finite and >= 0; got {self.sigma}")
        if self.kind not in KINDS:
            raise ValueError(f"MotorNoise kind must be one of {', '.join(map(repr, KINDS))}; got {self.kind!r}")
        for i, Mi in enumerate(self.matrices):
            Mi = np.asarray(Mi, float)
            if Mi.ndim != 2 or Mi.shape[0] != Mi.shape[1] or not np.isfinite(Mi).all():
                raise ValueError(f"MotorNoise matrices[{i}] must be a finite square m×m matrix; got shape "
                                 f"{Mi.shape}" + ("" if np.isfinite(Mi).all() else " with non-finite values"))

    def M(self, m: int) -> np.ndarray:
        """The stack (k, m, m) of noise matrices M_i."""
        if self.matrices:
            Ms = np.stack([np.asarray(Mi, float) for Mi in self.matrices])
            if Ms.shape[1:] != (m, m):
                raise ValueError(f"motor-noise matrices must be {m}×{m}; got {Ms.shape[1:]}")
            return Ms
        if self.sigma == 0:
            return np.zeros((0, m, m))
        if self.kind == "independent":
            return np.stack([self.sigma * np.diag(np.eye(m)[i]) for i in range(m)])
        if self.kind == "circular":
            if m != 2:
                raise ValueError("circular motor noise needs exactly 2 controls")
            return np.stack([self.sigma * np.eye(2), self.sigma * np.array([[0.0, 1.0], [-1.0, 0.0]])])
        raise ValueError(f"motor-noise kind must be 'independent' or 'circular'; got {self.kind!r}")

    def C(self, B: np.ndarray) -> np.ndarray:
        """The LQG model's C_i = B M_i (n×m each), for the solver; for a stack B (T, n, m) the
        stack (T, k, n, m)."""
        return np.einsum("...nm,imk->...ink", B, self.M(B.shape[-1]))

    @staticmethod
    def diagonal(Ms: np.ndarray) -> np.ndarray | None:
        """σ (m,) where the stack ``Ms`` (k, m, m) is M_i = σ_i e_i e_i' for i = 1..m (each
        actuator its own noise, the ``"independent"`` kind), else None."""
        k = len(Ms)
        if not k or Ms.shape[1] != k:
            return None
        sig = np.array([Ms[i, i, i] for i in range(k)])
        return sig if np.array_equal(Ms, sig[:, None, None] * np.eye(k)[:, :, None] * np.eye(k)[:, None, :]) else None

    def apply(self, u: np.ndarray, rng: np.random.Generator, Ms: np.ndarray | None = None,
              sigma: np.ndarray | None = None) -> np.ndarray:
        """Noisy commands for u (trials, m): one scalar ε_i per trial and matrix (``Ms``: the
        stack :meth:`M`, when the caller has formed it once; ``sigma``: its :meth:`diagonal`,
        which gives the products' numbers for finite commands, up to the sign of a zero, in
        fewer operations; a non-finite command stays non-finite in its own column only)."""
        Ms = self.M(u.shape[1]) if Ms is None else Ms
        if not len(Ms):
            return u
        eps = rng.standard_normal((u.shape[0], len(Ms)))
        if sigma is not None:  # u_i + ε_i (σ_i u_i): the loop below without its products with zeros
            eps *= u * sigma
            eps += u
            return eps
        out = u.copy()
        for i, Mi in enumerate(Ms):
            out += eps[:, i:i + 1] * (u @ Mi.T)
        return out
