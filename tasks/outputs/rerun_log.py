"""Batches of simulated trials as a Rerun recording (``.rrd``) with the layout it opens with.

:func:`log_trials` writes the arrays the closed-loop simulator returns (axis order trials,
time, ...) to a recording with one time line ``"t"`` (a duration, in seconds). Every time
series is sent whole with ``RecordingStream.send_columns`` (no per-step logging), through an
explicit ``rerun.RecordingStream`` (no global recording is created or changed), into a temporary
file that :func:`mjofc.tasks.outputs.results.atomic_write` renames into place. The viewer's
layout (:mod:`.rerun_blueprint`) is saved in the same file.

Entities, named with the model's names (``<k>`` the trial index, ``<hand>`` a hand site such as
``left_hand``, ``<state>`` a state label such as ``q_left_shoulder``, ``<control>`` an actuator)::

    trials/<k>/hand                   Points3D, the hands' positions over time (colour per hand)
    trials/<k>/hand/path              LineStrips3D (static), the whole path, one strip per hand
    trials/<k>/target                 Points3D over time
    trials/<k>/perturbation           Arrows3D at the hands (vector = perturbation_scale * force)
    trials/<k>/speed/<hand>           Scalars, hand speed (m/s)
    trials/<k>/lateral/<hand>         Scalars, signed lateral deviation (m) from the start-target line
    trials/<k>/x/<state>              Scalars, true state
    trials/<k>/xhat/<state>           Scalars, estimated state
    trials/<k>/u/<control>            Scalars, command (time t[:-1] when u has N-1 steps)
    trials/<k>/muscle_force/<control> Scalars
    mean/hand, mean/hand/path         Points3D, LineStrips3D: the mean hand position over all trials
    mean/hand_sd                      Ellipsoids3D at the mean, half sizes = SD over trials per axis
    mean/speed/<hand>, mean/lateral/<hand>          Scalars, means over all trials
    mean/position/<hand>/<axis>, mean/position_sd/<hand>/<axis>   Scalars (axis x, y, z)
    gains/L/<control>/<state>         Scalars, feedback gain entry over time

Every trial is logged one by one up to a size: :data:`MAX_SCALARS` values by default
(``max_trials`` chooses). :func:`read_recording` (:mod:`.rerun_read`) reads a recording back with
rerun's own chunk reader (``rerun.chunk.RrdReader``), :func:`read_blueprint` its layout.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .results import atomic_write
from .rerun_blueprint import read_blueprint
from .rerun_read import Series, entity_name, read_recording

__all__ = ["log_trials", "read_recording", "read_blueprint", "Recording", "Series", "entity_name", "MAX_SCALARS"]

_AXES = ("x", "y", "z")
# colours of the states in a true-versus-estimated panel (matplotlib's tab10)
_PALETTE = [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189], [140, 86, 75],
            [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207]]


# --------------------------------------------------------------------------- writing

#: Default cap on the values logged one trial at a time (point coordinates, vector components and
#: scalars, over all time steps): without ``max_trials``, as many trials are logged as fit under
#: it (at least one). A value takes about 30 bytes of the file (each sample carries its time
#: and a row id): two million values make about 60 MB; 200 bimanual trials are 1.3 million.
MAX_SCALARS = 2_000_000


@dataclasses.dataclass(frozen=True)
class Recording:
    """What :func:`log_trials` wrote: ``path``; ``trials_logged`` of ``trials`` trials logged one
    by one (the mean and SD always use every trial); ``scalars`` the values logged in all;
    ``max_scalars`` the cap that chose ``trials_logged`` (None when ``max_trials`` was given).
    Usable as a path (``os.fspath``)."""

    path: Path
    trials_logged: int
    trials: int
    scalars: int
    max_scalars: int | None

    def __fspath__(self) -> str:
        return str(self.path)

    def describe(self) -> str:
        """E.g. ``200 of 200 trials, 1.2 M values, with a blueprint``."""
        capped = (f"; at most {self.max_scalars / 1e6:g} M values by default, choose with --rerun-trials K"
                  if self.max_scalars is not None and self.trials_logged < self.trials else "")
        return f"{self.trials_logged} of {self.trials} trials, {self.scalars / 1e6:.2g} M values{capped}"


def _hands(a, name: str) -> np.ndarray:
    """(trials, N, k, 3) from (trials, N, k, 3) or (trials, N, 3)."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 3 and a.shape[-1] == 3:
        a = a[:, :, None, :]
    if a.ndim != 4 or a.shape[-1] != 3:
        raise ValueError(f"{name} must be (trials, N, k, 3) or (trials, N, 3), got shape {a.shape}")
    return a


def _series(a, name: str, n_trials: int) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3:
        raise ValueError(f"{name} must be (trials, time, k), got shape {a.shape}")
    if a.shape[0] != n_trials:
        raise ValueError(f"{name} has {a.shape[0]} trials but hand_pos has {n_trials}")
    return a


def _times(t: np.ndarray, n: int, name: str) -> np.ndarray:
    """The time stamps of a series of ``n`` samples: t (n == N) or t[:-1] (n == N - 1)."""
    if n == t.shape[0]:
        return t
    if n == t.shape[0] - 1:
        return t[:-1]
    raise ValueError(f"{name} has {n} time steps; expected N = {t.shape[0]} or N - 1")


def _names(names, n: int, label: str, default) -> list[str]:
    names = list(default if names is None else names)
    if len(names) != n:
        raise ValueError(f"{len(names)} names given for {label} with {n} entries")
    return [entity_name(s) for s in names]


def _lateral(hand: np.ndarray, tgt: np.ndarray | None) -> np.ndarray | None:
    """(trials, N, n_hands) signed lateral deviation of each hand from the line from its start in
    the direction of its target (:func:`mjofc.tasks.analysis.reach_metrics.lateral_position`):
    hand k's own target, or with one target for several hands (one cursor at their mean) the
    line parallel to the one from the hands' mean start to that target. None when undefined."""
    from ..analysis.reach_metrics import lateral_position

    if tgt is None:
        return None
    n_hands, n_targets = hand.shape[2], tgt.shape[2]
    out = []
    for h in range(n_hands):
        if n_targets == n_hands:
            goal = tgt[:, -1, h]
        elif n_targets == 1:
            goal = hand[:, 0, h] + tgt[:, -1, 0] - hand[:, 0].mean(axis=1)
        else:
            return None
        lat = lateral_position(hand[:, :, h], goal)
        if lat is None:
            return None
        out.append(lat)
    return np.stack(out, axis=2)


def log_trials(
    path,
    *,
    t,
    hand_pos,
    targets=None,
    x=None,
    xhat=None,
    u=None,
    muscle_force=None,
    perturbation=None,
    gains=None,
    state_names: Sequence[str] | None = None,
    app_id: str = "mjofc",
    max_trials: int | None = None,
    control_names: Sequence[str] | None = None,
    muscle_names: Sequence[str] | None = None,
    perturbation_scale: float = 0.01,
    recording_id: str | None = None,
    hand_names: Sequence[str] | None = None,
    hand_vel=None,
    states: Sequence[str] | None = None,
    state_groups: Mapping[str, Sequence[str]] | None = None,
    max_scalars: int = MAX_SCALARS,
    blueprint: bool = True,
) -> Recording:
    """Write a batch of trials to the Rerun recording ``path`` (``.rrd``); what was written is
    the returned :class:`Recording`.

    Shapes (trials first, then time; N = len(t)):
        t (N,) seconds; hand_pos (trials, N, n_hands, 3) or (trials, N, 3), world frame (m);
        hand_vel like hand_pos (m/s; default: finite differences of hand_pos);
        targets (trials, N, n_targets, 3) or (trials, N, 3); x, xhat (trials, N, n_x);
        u (trials, N-1, m) (or N steps); muscle_force (trials, N, nu) (or N-1);
        perturbation (trials, N, n_hands, 3) or (trials, N, 3), force (N) at the hands;
        gains (N-1, m, n_x) (or N steps).

    Names (the model's, as entity-path parts): ``hand_names`` the hand sites (default ``hand``,
    or ``hand0``, ``hand1``, ...); ``state_names`` the n_x states (default ``x0``, ...);
    ``control_names`` the commands (default 0, 1, ...); ``muscle_names`` the muscle forces
    (default: the control names when there are as many, else 0, 1, ...). ``states``: the states
    whose x and x̂ are logged (default all; the gains always name every state);
    ``state_groups``: {panel: state names} of the blueprint's true-versus-estimated panels
    (default one panel of the logged states).

    Trials logged one by one: ``max_trials`` of them; None: as many as fit under
    ``max_scalars`` values (:data:`MAX_SCALARS`), at least one. The mean and SD always use
    every trial. ``perturbation_scale``: arrow length per newton (m/N). ``blueprint``: save the
    viewer layout of :func:`mjofc.tasks.outputs.rerun_blueprint.trials_blueprint` in the file.
    A progress bar counts the trials on a terminal.
    """
    import rerun as rr

    from .executor import progress
    from .overlays import hand_rgba

    t = np.asarray(t, dtype=float).reshape(-1)
    n_steps = t.shape[0]
    if n_steps < 1:
        raise ValueError("t is empty")
    hand = _hands(hand_pos, "hand_pos")
    n_trials, _, n_hands, _ = hand.shape
    if hand.shape[1] != n_steps:
        raise ValueError(f"hand_pos has {hand.shape[1]} steps but t has {n_steps}")
    hands = _names(hand_names, n_hands, "hand_pos", ["hand"] if n_hands == 1 else [f"hand{h}" for h in range(n_hands)])
    vel = np.gradient(hand, t, axis=1) if hand_vel is None and n_steps > 1 else hand_vel
    vel = np.zeros_like(hand) if vel is None else _hands(vel, "hand_vel")
    if vel.shape != hand.shape:
        raise ValueError(f"hand_vel of shape {vel.shape} does not match hand_pos {hand.shape}")
    speed = np.linalg.norm(vel, axis=-1)                                   # (trials, N, n_hands)

    tgt = None if targets is None else _hands(targets, "targets")
    if tgt is not None and (tgt.shape[0] != n_trials or tgt.shape[1] != n_steps):
        raise ValueError(f"targets of shape {tgt.shape} do not match hand_pos {hand.shape}")
    lateral = _lateral(hand, tgt)
    pert = None if perturbation is None else _hands(perturbation, "perturbation")
    if pert is not None and pert.shape[:3] != hand.shape[:3]:
        raise ValueError(f"perturbation of shape {pert.shape} does not match hand_pos {hand.shape}")
    n_x = next((np.shape(a)[-1] for a in (x, xhat) if a is not None), 0)
    all_states = _names(state_names, n_x, "x", [f"x{i}" for i in range(n_x)]) if n_x else []
    chosen = all_states if states is None else [entity_name(s) for s in states]
    missing = [s for s in chosen if s not in all_states]
    if missing:
        raise ValueError(f"states {missing} are not among the state names")
    keep = [all_states.index(s) for s in chosen]
    groups = []  # (entity group, array (trials, n, k), times, names)
    controls: list[str] = []
    for label, arr in (("x", x), ("xhat", xhat), ("u", u), ("muscle_force", muscle_force)):
        if arr is None:
            continue
        a = _series(arr, label, n_trials)
        tt = _times(t, a.shape[1], label)
        if label in ("x", "xhat"):
            _names(state_names, a.shape[2], label, all_states)
            a, names = a[:, :, keep], chosen
        elif label == "u":
            names = controls = _names(control_names, a.shape[2], label, range(a.shape[2]))
        else:
            default = controls if control_names is not None and len(controls) == a.shape[2] else range(a.shape[2])
            names = _names(muscle_names, a.shape[2], label, default)
        groups.append((label, a, tt, names))
    L = None
    if gains is not None:
        L = np.asarray(gains, dtype=float)
        if L.ndim != 3:
            raise ValueError(f"gains must be (N-1, m, n_x), got shape {L.shape}")
        t_gain = _times(t, L.shape[0], "gains")
        rows = _names(control_names, L.shape[1], "the gains' rows", range(L.shape[1]))
        cols = _names(state_names, L.shape[2], "the gains' columns", [f"x{i}" for i in range(L.shape[2])])

    per_trial = n_steps * n_hands * (3 + 3 + 1 + (lateral is not None) + (6 if pert is not None else 0))
    per_trial += 0 if tgt is None else n_steps * tgt.shape[2] * 3
    per_trial += sum(a.shape[1] * a.shape[2] for _, a, _, _ in groups)
    if max_trials is None:
        shown, cap = max(1, min(n_trials, int(max_scalars) // max(1, per_trial))), int(max_scalars)
    else:
        shown, cap = max(0, min(int(max_trials), n_trials)), None
    n_values = shown * per_trial + n_steps * n_hands * (3 + 3 + 6 + 1 + (lateral is not None))
    n_values += 0 if L is None else L.size
    colors = [(np.asarray(hand_rgba(h)[:3]) * 255).astype(int).tolist() for h in range(n_hands)]

    def scalars(stream, entity: str, tt: np.ndarray, values: np.ndarray, style=None) -> None:
        stream.send_columns(
            entity,
            indexes=[rr.TimeColumn("t", duration=tt)],
            columns=rr.Scalars.columns(scalars=np.ascontiguousarray(values, dtype=float)),
        )
        if style is not None:
            stream.log(entity, style, static=True)

    def points(stream, entity: str, tt: np.ndarray, pts: np.ndarray, radius: float, color) -> None:
        n, k = pts.shape[:2]
        stream.send_columns(
            entity,
            indexes=[rr.TimeColumn("t", duration=tt)],
            columns=rr.Points3D.columns(positions=pts.reshape(n * k, 3)).partition([k] * n),
        )
        stream.log(entity, rr.Points3D.from_fields(radii=radius, colors=color), static=True)

    def path_strips(stream, entity: str, pts: np.ndarray, radius: float) -> None:
        finite = [pts[np.all(np.isfinite(pts[:, h]), axis=1), h] for h in range(pts.shape[1])]
        stream.log(entity, rr.LineStrips3D(finite, colors=colors, radii=radius, labels=hands), static=True)

    def per_hand(stream, base: str, kind: str, values: np.ndarray, width: float) -> None:
        for h, name in enumerate(hands):
            scalars(stream, f"{base}/{kind}/{name}", t, values[:, h],
                    rr.SeriesLines(colors=colors[h], widths=width, names=name))

    def write(tmp: str) -> None:
        stream = rr.RecordingStream(app_id, recording_id=recording_id)
        layout = None
        if blueprint:
            from .rerun_blueprint import trials_blueprint

            finite = hand[np.all(np.isfinite(hand), axis=-1)]
            center = finite.mean(axis=0) if finite.size else np.zeros(3)
            span = float(np.ptp(finite[:, :2], axis=0).max()) if finite.size else 1.0
            named = {"states": chosen} if state_groups is None else {
                g: [entity_name(s) for s in names if entity_name(s) in chosen] for g, names in state_groups.items()}
            layout = trials_blueprint(trials=shown, hands=hands, center=center, span=span,
                                      lateral=lateral is not None, controls=controls if u is not None else [],
                                      state_groups=named if x is not None and xhat is not None else {})
        stream.save(tmp, default_blueprint=layout)
        try:
            for k in progress(range(shown), shown, f"writing {Path(path).name}"):
                base = f"trials/{k}"
                points(stream, f"{base}/hand", t, hand[k], 0.01, colors)
                path_strips(stream, f"{base}/hand/path", hand[k], 0.002)
                per_hand(stream, base, "speed", speed[k], 1.0)
                if lateral is not None:
                    per_hand(stream, base, "lateral", lateral[k], 1.0)
                if tgt is not None:
                    points(stream, f"{base}/target", t, tgt[k], 0.015, [30, 180, 60])
                if pert is not None:
                    n = n_steps * n_hands
                    stream.send_columns(
                        f"{base}/perturbation",
                        indexes=[rr.TimeColumn("t", duration=t)],
                        columns=rr.Arrows3D.columns(
                            origins=hand[k].reshape(n, 3),
                            vectors=(perturbation_scale * pert[k]).reshape(n, 3),
                        ).partition([n_hands] * n_steps),
                    )
                    stream.log(f"{base}/perturbation", rr.Arrows3D.from_fields(colors=[220, 30, 30]),
                               static=True)
                for label, a, tt, names in groups:
                    for j, name in enumerate(names):
                        style = None
                        if k == 0 and label in ("x", "xhat"):  # the true-versus-estimated panels
                            style = rr.SeriesLines(colors=_PALETTE[j % len(_PALETTE)], widths=2.5 if label == "x" else 1.0,
                                                   names=f"{name} ({'true' if label == 'x' else 'estimated'})")
                        scalars(stream, f"{base}/{label}/{name}", tt, a[k, :, j], style)

            mean = hand.mean(axis=0)
            sd = hand.std(axis=0, ddof=1) if n_trials > 1 else np.zeros_like(mean)
            points(stream, "mean/hand", t, mean, 0.012, [0, 0, 0])
            path_strips(stream, "mean/hand/path", mean, 0.004)
            stream.send_columns(
                "mean/hand_sd",
                indexes=[rr.TimeColumn("t", duration=t)],
                columns=rr.Ellipsoids3D.columns(
                    centers=mean.reshape(-1, 3), half_sizes=np.maximum(sd, 1e-9).reshape(-1, 3)
                ).partition([n_hands] * n_steps),
            )
            per_hand(stream, "mean", "speed", speed.mean(axis=0), 3.0)
            if lateral is not None:
                per_hand(stream, "mean", "lateral", lateral.mean(axis=0), 3.0)
            for h, name in enumerate(hands):
                for a, axis in enumerate(_AXES):
                    scalars(stream, f"mean/position/{name}/{axis}", t, mean[:, h, a])
                    scalars(stream, f"mean/position_sd/{name}/{axis}", t, sd[:, h, a])

            if L is not None:
                for r, row in enumerate(rows):
                    for c, col in enumerate(cols):
                        scalars(stream, f"gains/L/{row}/{col}", t_gain, L[:, r, c])
            stream.flush()
        finally:
            stream.disconnect()

    out = atomic_write(path, write)
    return Recording(Path(out), shown, n_trials, int(n_values), cap)
