r"""Trials of a fixed infinite-horizon policy (Li, Mazzoni, Song & Qian 2018): batched
Euler–Maruyama integration of eqs 2.5–2.8 (the starred plant 2.4–2.6 under the estimator 2.7 and
the control law 2.8), its expected path, and the schedules of sensory gates (Li et al.'s
K_s = 0, vision off) and target jumps.

Arrays are (trials, time, …) (SDETrials) or (time, …) (expected_path).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from .._checks import as_array, positive_float, positive_int
from .._threads import one_blas_thread
from .solver import InfiniteHorizonPolicy

__all__ = ["SDETrials", "simulate_sde", "expected_path", "DIVERGED"]


@dataclass(frozen=True, eq=False)
class SDETrials:
    """Euler–Maruyama trials of an :class:`InfiniteHorizonPolicy`: t (N,); x (T, N, N*) the
    augmented true state [x; x_1; ...]; xhat (T, N, N*); u (T, N-1, m); cost_rate (T, N-1) the
    instantaneous cost x̃'U x̃ + x'Q x + u'R u."""

    t: np.ndarray
    x: np.ndarray
    xhat: np.ndarray
    u: np.ndarray
    cost_rate: np.ndarray

    def position(self, n: int, index: int = 0) -> np.ndarray:
        """The plant's state component ``index`` (e.g. position) of x, (T, N)."""
        return self.x[:, :, index]


def _steps(duration, dt) -> int:
    """The number of Euler steps of a trial, after checking ``duration`` and ``dt``."""
    dt = positive_float("dt", dt, "the time step in seconds")
    duration = positive_float("duration", duration, "the trial length in seconds")
    steps = int(round(duration / dt))
    if steps < 1:
        raise ValueError(f"duration must be at least one step dt = {dt}; got {duration}")
    return steps


def _start(name: str, value, n: int, T: int | None = None) -> np.ndarray:
    """A finite start state (n,) (also given as (1, n)), or (T, n) when ``T`` is given."""
    x = as_array(name, value)
    if x.size == n and (x.ndim <= 1 or x.shape == (1, n)):
        return x.reshape(n)
    if T is not None and x.shape == (T, n):
        return x
    want = f"(n,) = ({n},)" + (f" or (n_trials, n) = {(T, n)}" if T is not None else "")
    raise ValueError(f"{name} must have shape {want}: the plant state relative to the target; got {x.shape}")


def _is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _schedule(policy: InfiniteHorizonPolicy, duration: float, dt: float, gates, jumps) -> dict:
    """Check the gate windows (modality, start, end) and target jumps (time, delta) against the
    trial; return {step: summed delta (n,)} of the jumps."""
    f = len(policy.columns)
    for i, g in enumerate(gates):
        try:
            s, a, b = g
        except (TypeError, ValueError):
            raise ValueError(f"gates[{i}] must be (modality index, start s, end s); got {g!r}") from None
        if isinstance(s, (bool, np.bool_)) or not isinstance(s, (numbers.Integral, np.integer)):
            raise TypeError(f"gates[{i}]: the modality index must be an integer; got {s!r}")
        if not (0 <= s < f):
            raise ValueError(f"gate modality index {s} is outside 0..{f - 1}")
        if not (_is_real(a) and _is_real(b)):
            raise TypeError(f"gates[{i}]: start and end must be numbers (seconds); got ({a!r}, {b!r})")
        if not (0 <= a <= b <= duration + 1e-12):
            raise ValueError(f"gate window ({a}, {b}) is outside the trial (0 to {duration:g} s)")
    steps = int(round(duration / dt))
    jump_steps = {}
    for i, j in enumerate(jumps):
        try:
            time, delta = j
        except (TypeError, ValueError):
            raise ValueError(f"jumps[{i}] must be (time s, delta (n,)); got {j!r}") from None
        if not _is_real(time):
            raise TypeError(f"jumps[{i}]: the jump time must be a number (seconds); got {time!r}")
        if not np.isfinite(time):
            raise ValueError(f"jumps[{i}]: the jump time must be finite; got {time!r}")
        delta = as_array(f"jumps[{i}] delta", delta)
        if delta.size != policy.n or delta.ndim > 1:
            raise ValueError(f"jumps[{i}] delta must have shape (n,) = ({policy.n},) (the target "
                             f"displacement in plant-state coordinates); got {delta.shape}")
        k = int(round(time / dt))
        if not 0 <= k < steps:
            raise ValueError(f"target jump at {time} s is outside the trial (0 to {duration:g} s)")
        jump_steps[k] = jump_steps.get(k, np.zeros(policy.n)) + delta.reshape(policy.n)
    return jump_steps


def _gated(gates, time: float) -> tuple:
    """The modalities whose gate window holds ``time``."""
    return tuple(sorted({s for s, a, b in gates if a <= time < b}))


def expected_path(policy: InfiniteHorizonPolicy, x0, duration: float, *, dt: float = 1e-3, gates=(), jumps=(),
                  until=None) -> np.ndarray:
    """E[x*] (T+1, N*) of :func:`simulate_sde`'s Euler scheme for the same start, gates and
    jumps — its infinite-trial mean: every noise increment has zero mean and is independent of
    the current state, so the mean of [x*; x̂*] follows the noise-free recursion
    I + dt·:meth:`~InfiniteHorizonPolicy.mean_closed_loop`. ``until(X_so_far) -> bool`` stops
    early (checked every 1,000 steps). Raises FloatingPointError if the path diverges."""
    n, N = policy.n, policy.A_star.shape[0]
    steps = _steps(duration, dt)
    jump_steps = _schedule(policy, duration, dt, gates, jumps)
    mats = {}
    z = np.tile(_start("x0", x0, n), 2 * N // n)
    X = np.empty((steps + 1, N))
    for k in range(steps):
        if k in jump_steps:
            z[:n] -= jump_steps[k]
        X[k] = z[:N]
        off = _gated(gates, k * dt)
        if off not in mats:
            mats[off] = np.eye(2 * N) + dt * policy.mean_closed_loop(off)
        z = mats[off] @ z
        if k % 1000 == 999:
            if not np.abs(z).max() < DIVERGED:
                _diverged(policy, gates, k * dt)
            if until is not None and until(X[:k + 1]):
                return X[:k + 1]
    if not np.abs(z).max() < DIVERGED:
        _diverged(policy, gates, duration)
    X[steps] = z[:N]
    return X


def simulate_sde(policy: InfiniteHorizonPolicy, x0, duration: float, n_trials: int, rng: np.random.Generator,
                 *, dt: float = 1e-3, gates=(), jumps=(), xhat0=None) -> SDETrials:
    """Batched Euler–Maruyama simulation of eqs 2.5–2.8 under the fixed policy (K, L).

    ``x0`` (n,) or (T, n): the initial plant state relative to the target (the delayed copies
    start equal to it, as for a plant at rest; the estimate starts at the same value unless
    ``xhat0`` is given). ``gates``: (modality index s, start, end) windows with K_s = 0 (Li et
    al.'s vision off); ``jumps``: (time, delta (n,)) target jumps, i.e. x ← x - delta at that
    time (x is the effector relative to the target; the delayed copies and the estimate learn of
    it only through the senses). Random draws come from ``rng``, in a fixed order per step.
    Raises ``FloatingPointError`` when the state diverges (naming the likely cause).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    n, T = policy.n, positive_int("n_trials", n_trials)
    As, Bs, Cs, Ds, Gs = policy.A_star, policy.B_star, policy.C_star, policy.D_star, policy.G_star
    Nst = As.shape[0]
    steps = _steps(duration, dt)
    jump_steps = _schedule(policy, duration, dt, gates, jumps)
    x0 = np.broadcast_to(_start("x0", x0, n, T), (T, n))
    reps = Nst // n
    x = np.tile(x0, (1, reps))
    xhat = x.copy() if xhat0 is None else np.tile(np.broadcast_to(_start("xhat0", xhat0, n, T), (T, n)), (1, reps))
    K_by_gates = {}
    X = np.empty((T, steps + 1, Nst))
    XH = np.empty((T, steps + 1, Nst))
    Uo = np.empty((T, steps, policy.L.shape[0]))
    rate = np.empty((T, steps))
    sq = np.sqrt(dt)
    Lt, Ct, At_, Bt_ = policy.L.T, Cs.T, As.T, Bs.T
    Qn, Un, R = policy.Q_star[:n, :n], policy.U_star[:n, :n], policy.R
    with one_blas_thread(), np.errstate(over="ignore", invalid="ignore"):
        for k in range(steps):
            if k % 100 == 99 and not np.abs(x).max() < DIVERGED:   # nan or overflow included
                _diverged(policy, gates, k * dt)
            if k in jump_steps:
                x[:, :n] -= jump_steps[k]
            X[:, k], XH[:, k] = x, xhat
            u = -xhat @ Lt
            Uo[:, k] = u
            e = x[:, :n] - xhat[:, :n]   # U* and Q* act on the plant block only (eq A.1)
            xp = x[:, :n]
            rate[:, k] = ((e @ Un) * e).sum(1) + ((xp @ Qn) * xp).sum(1) + ((u @ R) * u).sum(1)
            # observation increment dy* = C* x* dt + Σ_s Z_s* x* dδ_s + D* dξ
            dy = x @ Ct * dt + (rng.standard_normal((T, Ds.shape[1])) * sq) @ Ds.T
            for Zs in policy.Z_star:
                if np.any(Zs):
                    dy += (rng.standard_normal((T, 1)) * sq) * (x @ Zs.T)
            # plant increment
            dx = (x @ At_ + u @ Bt_) * dt + (rng.standard_normal((T, Gs.shape[1])) * sq) @ Gs.T
            for Fi in policy.F_star:
                dx += (rng.standard_normal((T, 1)) * sq) * (x @ Fi.T)
            for Yj in policy.Y_star:
                dx += (rng.standard_normal((T, 1)) * sq) * (u @ Yj.T)
            off = _gated(gates, k * dt)
            if off not in K_by_gates:
                K_by_gates[off] = policy.gated_K(off)
            Kk = K_by_gates[off]
            xhat = xhat + (xhat @ At_ + u @ Bt_) * dt + (dy - xhat @ Ct * dt) @ Kk.T
            x = x + dx
        X[:, steps], XH[:, steps] = x, xhat
    if not (np.abs(x).max() < DIVERGED and np.abs(xhat).max() < DIVERGED):
        _diverged(policy, gates, duration)
    return SDETrials(t=np.arange(steps + 1) * dt, x=X, xhat=XH, u=Uo, cost_rate=rate)


DIVERGED = 1e12   # |state| beyond this (SI units of a body) counts as a diverged simulation


def _diverged(policy: InfiniteHorizonPolicy, gates, time: float):
    """Raise the error for a simulation whose state overflowed, naming the likely cause."""
    # the modalities that are off together, at the start of each gate window
    off_sets = {tuple(sorted(s for s, a, b in gates if a <= start < b)) for _, start, _ in gates}
    rates = {off: policy.mean_growth_rate(off) for off in sorted(off_sets | {()})}
    bad = [f"modalities {list(off)} off: growth rate {r:+.3g}/s" for off, r in rates.items() if off and r > 0]
    hint = ("; the gated loop is unstable (" + "; ".join(bad) + ") — the policy was optimized with every "
            "modality on, so shorten the gate or solve a policy without that modality") if bad else \
        ("; the mean closed loop is stable, so the multiplicative noise drove it (check the noise scales and dt)")
    raise FloatingPointError(f"simulate_sde diverged (|state| > {DIVERGED:g} or not finite by t = {time:g} s){hint}")
