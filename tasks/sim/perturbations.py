"""Perturbations applied to the MuJoCo plant through ``xfrc_applied`` (world frame).

Each perturbation acts on a named body at a point (a site, typically the hand) and returns
forces (trials, 3) from the batched hand position and velocity; the closed loop converts a
force at the site into MuJoCo's body wrench [force; torque about the body's centre of mass].
All are schedulable per trial (``trials``: a boolean mask or per-trial gains) and in time
(``window``: (start, end) s).

* :class:`VelocityField`: F = M v (curl fields, the Shadmehr & Mussa-Ivaldi 1994 field in
  Cartesian form, lateral fields); :func:`curl_field`, :func:`lateral_field` build M.
* :class:`PositionField`: F = -k (p - anchor) (springs; a force channel with ``axis``).
* :class:`ConstantForce`: a fixed force, e.g. a pulse when given a short window.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["check_window", "Perturbation", "VelocityField", "PositionField", "ConstantForce", "curl_field",
           "lateral_field"]


@dataclass(frozen=True)
class Perturbation:
    """A force on ``body`` at ``site`` in ``window`` (start, end) s, 0 <= start < end (end may be
    inf), for ``trials``; arguments are checked on construction."""

    body: str
    site: str
    window: tuple = (0.0, np.inf)
    trials: object = None  # None: all; bool mask (T,) or gains (T,)

    def __post_init__(self):
        what = type(self).__name__
        for arg in ("body", "site"):
            if not isinstance(getattr(self, arg), str):
                raise TypeError(f"{what} {arg} must be a {'body' if arg == 'body' else 'site'} name (str); "
                                f"got {getattr(self, arg)!r}")
        object.__setattr__(self, "window", check_window(what, self.window))
        if self.trials is not None:
            g = _floats(what, "trials", self.trials)
            if g.ndim != 1:
                raise ValueError(f"{what} trials must be None, a boolean mask or gains of shape (n_trials,); "
                                 f"got shape {g.shape}")

    def gain(self, time: float, n_trials: int) -> np.ndarray | None:
        """Per-trial multiplier at ``time`` (None when inactive)."""
        if not (self.window[0] <= time < self.window[1]):
            return None
        if self.trials is None:
            return np.ones(n_trials)
        g = np.asarray(self.trials, float)
        if g.shape != (n_trials,):
            raise ValueError(f"perturbation trials mask/gains must have shape ({n_trials},); got {g.shape}")
        return g

    def force(self, pos: np.ndarray, vel: np.ndarray, time: float) -> np.ndarray:  # pragma: no cover
        """Forces (trials, 3) in N at the site, from its position and velocity (trials, 3) at ``time`` s."""
        raise NotImplementedError


@dataclass(frozen=True)
class VelocityField(Perturbation):
    """F = M v, M (3, 3) or (2, 2) (planar, in x-y) in N·s/m."""

    matrix: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self):
        super().__post_init__()
        M = _floats("VelocityField", "matrix", self.matrix)
        if M.shape not in ((2, 2), (3, 3)):
            raise ValueError(f"VelocityField matrix must be 2×2 (planar, x-y) or 3×3 (N·s/m); got shape {M.shape}")

    def force(self, pos, vel, time=0.0):
        M = np.asarray(self.matrix, float)
        if M.shape == (2, 2):
            M3 = np.zeros((3, 3))
            M3[:2, :2] = M
            M = M3
        return vel @ M.T


@dataclass(frozen=True)
class PositionField(Perturbation):
    """F = -k (p - anchor), optionally only along ``axis`` (a force channel's walls)."""

    stiffness: float = 0.0
    anchor: tuple = (0.0, 0.0, 0.0)
    axis: tuple | None = None

    def __post_init__(self):
        super().__post_init__()
        _floats("PositionField", "stiffness", self.stiffness, shape=())
        _floats("PositionField", "anchor", self.anchor, shape=(3,))
        if self.axis is not None:
            a = _floats("PositionField", "axis", self.axis, shape=(3,))
            if not np.linalg.norm(a) > 0:
                raise ValueError("PositionField axis must be a non-zero 3-vector (the direction the spring acts "
                                 f"along), or None for all directions; got {self.axis!r}")

    def force(self, pos, vel, time=0.0):
        d = pos - np.asarray(self.anchor, float)
        if self.axis is not None:
            a = np.asarray(self.axis, float) / np.linalg.norm(self.axis)
            d = np.outer(d @ a, a)
        return -self.stiffness * d


@dataclass(frozen=True)
class ConstantForce(Perturbation):
    vector: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        super().__post_init__()
        _floats("ConstantForce", "vector", self.vector, shape=(3,))

    def force(self, pos, vel, time=0.0):
        return np.broadcast_to(np.asarray(self.vector, float), pos.shape).copy()


def check_window(what: str, window) -> tuple[float, float]:
    """``window`` as (start, end) floats with 0 <= start < end (start finite, end may be inf)."""
    try:
        start, end = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ValueError(f"{what} window must be (start, end) in seconds; got {window!r}") from None
    if not (np.isfinite(start) and 0 <= start < end):
        raise ValueError(f"{what} window must have a finite start before its end (s), 0 <= start < end "
                         f"(end may be inf); got {window!r}")
    return start, end


def _floats(what: str, arg: str, value, shape=None) -> np.ndarray:
    """``value`` as a finite float array (of ``shape`` if given), else an error naming ``what.arg``."""
    if isinstance(value, (str, bytes)) or (shape == () and isinstance(value, (bool, np.bool_))):
        raise TypeError(f"{what} {arg} must be {'a real number' if shape == () else 'numeric'}; got {value!r}")
    try:
        a = np.asarray(value, float)
    except (TypeError, ValueError):
        raise TypeError(f"{what} {arg} must be {'a real number' if shape == () else 'numeric'}; got {value!r}") from None
    if shape is not None and a.shape != shape:
        want = "a number" if shape == () else f"{shape[0]} numbers (x, y, z)"
        raise ValueError(f"{what} {arg} must be {want}; got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{what} {arg} must be finite (no NaN or inf); got {a.tolist()}")
    return a


def curl_field(b: float = 13.0) -> np.ndarray:
    """A clockwise curl field F = b [0 1; -1 0] v (N·s/m), planar."""
    return b * np.array([[0.0, 1.0], [-1.0, 0.0]])


def lateral_field(gain: float, direction: int = 1) -> np.ndarray:
    """A lateral (x) force proportional to the forward (y) velocity: F_x = direction·gain·v_y."""
    if direction not in (-1, 1):
        raise ValueError("direction must be +1 (rightward) or -1 (leftward)")
    return np.array([[0.0, direction * gain], [0.0, 0.0]])
