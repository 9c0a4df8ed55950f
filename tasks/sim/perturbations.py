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

The schedule of a trial's other events is here too: :class:`Gate` (a sensory modality switched
off over a window) and :class:`TargetJump` (a target block moved at a time). Each thing has one
check: :func:`check_window` (a time window), :func:`check_gates`, :func:`check_jumps` and
:func:`check_perturbations` (against the model and the trial's duration).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Perturbation", "VelocityField", "PositionField", "ConstantForce", "curl_field", "lateral_field",
           "Gate", "TargetJump", "check_window", "check_gates", "check_jumps", "check_perturbations"]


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
    """``window`` as (start, end) floats with 0 <= start < end (start finite, end may be inf): the
    one check of a time window, for perturbations and sensory gates alike."""
    try:
        start, end = window
    except (TypeError, ValueError):
        raise ValueError(f"{what} window must be (start, end) in seconds; got {window!r}") from None
    for part, value, kind in (("start", start, "a finite number"), ("end", end, "a number (inf: no end)")):
        try:
            if isinstance(value, (str, bytes, bool, np.bool_)):
                raise TypeError
            float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{what} window must be (start, end) in seconds; {what} {part} must be {kind}; "
                             f"got {value!r}") from None
    start, end = float(start), float(end)
    if not (np.isfinite(start) and 0 <= start < end):
        raise ValueError(f"{what} window must have a finite start before its end (s), 0 <= start < end "
                         f"(end may be inf); got {window!r}")
    return start, end


@dataclass(frozen=True)
class Gate:
    """Switch a sensory modality off (its K columns set to 0) over ``window`` = (start, end) s."""

    modality: str
    window: tuple


@dataclass(frozen=True)
class TargetJump:
    """At ``time`` (s) the target block ``target`` moves by ``delta``; the controller sees it
    (the target states of its estimate jump too). ``trials``: None (all) or a boolean mask."""

    target: str
    time: float
    delta: tuple
    trials: object = None


# --- the checks of a trial's schedule: one per thing, used by the batched closed loop and the
# --- dm-control environments alike (``lqg``: an LQGModel; its sensor models and target blocks)
def check_gates(lqg, gates, duration: float) -> None:
    """Each gate names a modality of ``lqg`` and a window (:func:`check_window`) inside the trial
    (0 to ``duration`` s)."""
    names = [sm.name for sm in lqg.sensor_models]
    for g in gates:
        if g.modality not in names:
            raise ValueError(f"unknown modality {g.modality!r} in gate; modalities: {', '.join(names)}")
        start, end = check_window("gate", g.window)
        if end > duration + 1e-12:
            raise ValueError(f"gate window {g.window} is outside the trial (0 to {duration:g} s)")


def check_jumps(lqg, jumps, duration: float, n_trials: int | None = None) -> None:
    """Each target jump names a target block of ``lqg``, happens inside the trial (0 <= time <
    ``duration`` s), moves the block by finite numbers (one per state of the block, or one for
    all) and, with ``n_trials`` given, has a trials mask of shape (n_trials,)."""
    for jp in jumps:
        if jp.target not in lqg.target_names:
            raise ValueError(f"unknown target block {jp.target!r} in jump; target blocks: "
                             f"{', '.join(lqg.target_names) or 'none'}")
        t = jp.time
        expected = (f"target jump time must be a number of seconds inside the trial (0 to {duration:g} s, "
                    "the end excluded)")
        if isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real) or not np.isfinite(t):
            raise ValueError(f"{expected}; got {t!r}")
        if not 0 <= t < duration:
            raise ValueError(f"{expected}; got {float(t)!r}, outside the trial")
        blk = lqg.blocks[jp.target]
        size = blk.stop - blk.start
        try:
            delta = np.atleast_1d(np.asarray(jp.delta, float))
        except (TypeError, ValueError):
            delta = None
        if delta is None or delta.shape not in ((1,), (size,)) or not np.isfinite(delta).all():
            shown = tuple(delta.tolist()) if delta is not None and delta.ndim == 1 else jp.delta
            raise ValueError(f"jump of {jp.target!r}: delta must be {size} finite number(s) (the size of "
                             f"the target block, or one for all); got {shown!r}")
        if n_trials is not None and jp.trials is not None and np.shape(jp.trials) != (n_trials,):
            raise ValueError(f"jump trials mask must have shape ({n_trials},); got {np.shape(jp.trials)}")


def check_perturbations(perturbations, duration: float) -> None:
    """Each perturbation's window starts inside the trial (0 to ``duration`` s) and before it
    ends (the end may be later, e.g. the default ``inf``): one that never acts is an error."""
    for pz in perturbations:  # the window itself is checked when the perturbation is made
        start = pz.window[0]
        if not start < duration:
            raise ValueError(f"{type(pz).__name__} on {pz.body!r}: window {pz.window} starts outside the "
                             f"trial (0 to {duration:g} s), so it would never act; move its start into the trial")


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
