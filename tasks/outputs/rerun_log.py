"""Batches of simulated trials as a Rerun recording (``.rrd``), and reading one back.

:func:`log_trials` writes the arrays the closed-loop simulator returns (axis order trials,
time, ...) to a recording with one time line ``"t"`` (a duration, in seconds). Every time
series is sent whole with ``RecordingStream.send_columns`` (no per-step logging), through an
explicit ``rerun.RecordingStream`` (no global recording is created or changed), into a temporary
file that :func:`mjofc.tasks.outputs.results.atomic_write` renames into place.

Entities (``<k>`` is the trial index, ``<name>`` a state name, ``<j>`` a control index)::

    trials/<k>/hand               Points3D, the hands' positions over time
    trials/<k>/hand/path          LineStrips3D (static), the whole hand path, one strip per hand
    trials/<k>/target             Points3D over time
    trials/<k>/x/<name>           Scalars, true state
    trials/<k>/xhat/<name>        Scalars, estimated state
    trials/<k>/u/<j>              Scalars, command (time t[:-1] when u has N-1 steps)
    trials/<k>/muscle_force/<j>   Scalars
    trials/<k>/perturbation       Arrows3D at the hands (vector = perturbation_scale * force)
    mean/hand                     Points3D, mean hand position over the trials
    mean/hand/path                LineStrips3D (static)
    mean/hand_sd                  Ellipsoids3D at the mean, half sizes = SD over trials per axis
    mean/hand/<axis>, mean/hand_sd/<axis>   Scalars (axis x, y, z; h<i>_x ... for several hands)
    gains/L/<row>_<col>           Scalars, feedback gain entry over time

:func:`read_recording` reads a recording back with rerun's own chunk reader
(``rerun.chunk.RrdReader``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, NamedTuple, Sequence

import numpy as np

from .results import atomic_write

__all__ = ["log_trials", "read_recording", "Series", "entity_name"]

_AXES = ("x", "y", "z")


class Series(NamedTuple):
    """Values of one component over the time line: ``t`` (n,) seconds (``None`` for static
    data) and ``values`` (n, ...) (an object array of per-row arrays when rows differ)."""

    t: np.ndarray | None
    values: Any


def entity_name(name: Any) -> str:
    """``name`` as one entity-path part: characters other than letters, digits, ``_ - .``
    become ``_`` (so a name never splits the path)."""
    s = re.sub(r"[^A-Za-z0-9_.\-]", "_", str(name))
    return s or "_"


# --------------------------------------------------------------------------- writing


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


def _axis_names(n_hands: int) -> list[str]:
    if n_hands == 1:
        return list(_AXES)
    return [f"h{h}_{a}" for h in range(n_hands) for a in _AXES]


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
) -> Path:
    """Write a batch of trials to the Rerun recording ``path`` (``.rrd``) and return the path.

    Shapes (trials first, then time; N = len(t)):
        t (N,) seconds; hand_pos (trials, N, n_hands, 3) or (trials, N, 3), world frame (m);
        targets (trials, N, n_targets, 3) or (trials, N, 3); x, xhat (trials, N, n_x);
        u (trials, N-1, m) (or N steps); muscle_force (trials, N, nu) (or N-1);
        perturbation (trials, N, n_hands, 3) or (trials, N, 3), force (N) at the hands;
        gains (N-1, m, n_x) (or N steps).

    state_names: names of the n_x state entries (default ``x0``, ``x1``, ...);
    control_names / muscle_names: names of the u and muscle-force entries (default 0, 1, ...).
    max_trials: log only the first ``max_trials`` trials individually (the batch mean and SD
    always use every trial). perturbation_scale: arrow length per newton (m/N).
    """
    import rerun as rr

    t = np.asarray(t, dtype=float).reshape(-1)
    n_steps = t.shape[0]
    if n_steps < 1:
        raise ValueError("t is empty")
    hand = _hands(hand_pos, "hand_pos")
    n_trials, _, n_hands, _ = hand.shape
    if hand.shape[1] != n_steps:
        raise ValueError(f"hand_pos has {hand.shape[1]} steps but t has {n_steps}")
    shown = n_trials if max_trials is None else max(0, min(int(max_trials), n_trials))

    tgt = None if targets is None else _hands(targets, "targets")
    if tgt is not None and (tgt.shape[0] != n_trials or tgt.shape[1] != n_steps):
        raise ValueError(f"targets of shape {tgt.shape} do not match hand_pos {hand.shape}")
    pert = None if perturbation is None else _hands(perturbation, "perturbation")
    if pert is not None and pert.shape[:3] != hand.shape[:3]:
        raise ValueError(f"perturbation of shape {pert.shape} does not match hand_pos {hand.shape}")
    groups = []  # (entity group, array, names)
    for label, arr, names in (
        ("x", x, state_names),
        ("xhat", xhat, state_names),
        ("u", u, control_names),
        ("muscle_force", muscle_force, muscle_names),
    ):
        if arr is None:
            continue
        a = _series(arr, label, n_trials)
        tt = _times(t, a.shape[1], label)
        if names is None:
            names = [f"x{i}" for i in range(a.shape[2])] if label in ("x", "xhat") else list(range(a.shape[2]))
        if len(names) != a.shape[2]:
            raise ValueError(f"{len(names)} names given for {label} with {a.shape[2]} entries")
        groups.append((label, a, tt, [entity_name(n) for n in names]))
    L = None
    if gains is not None:
        L = np.asarray(gains, dtype=float)
        if L.ndim != 3:
            raise ValueError(f"gains must be (N-1, m, n_x), got shape {L.shape}")
        t_gain = _times(t, L.shape[0], "gains")

    def scalars(stream, entity: str, tt: np.ndarray, values: np.ndarray) -> None:
        stream.send_columns(
            entity,
            indexes=[rr.TimeColumn("t", duration=tt)],
            columns=rr.Scalars.columns(scalars=np.ascontiguousarray(values, dtype=float)),
        )

    def points(stream, entity: str, tt: np.ndarray, pts: np.ndarray, radius: float, color) -> None:
        n, k = pts.shape[:2]
        stream.send_columns(
            entity,
            indexes=[rr.TimeColumn("t", duration=tt)],
            columns=rr.Points3D.columns(positions=pts.reshape(n * k, 3)).partition([k] * n),
        )
        stream.log(entity, rr.Points3D.from_fields(radii=radius, colors=color), static=True)

    def path_strips(stream, entity: str, pts: np.ndarray, color) -> None:
        finite = [pts[np.all(np.isfinite(pts[:, h]), axis=1), h] for h in range(pts.shape[1])]
        stream.log(entity, rr.LineStrips3D(finite, colors=color), static=True)

    def write(tmp: str) -> None:
        stream = rr.RecordingStream(app_id, recording_id=recording_id)
        stream.save(tmp)
        try:
            for k in range(shown):
                base = f"trials/{k}"
                points(stream, f"{base}/hand", t, hand[k], 0.01, [40, 90, 230])
                path_strips(stream, f"{base}/hand/path", hand[k], [40, 90, 230])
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
                        scalars(stream, f"{base}/{label}/{name}", tt, a[k, :, j])

            mean = hand.mean(axis=0)
            sd = hand.std(axis=0, ddof=1) if n_trials > 1 else np.zeros_like(mean)
            points(stream, "mean/hand", t, mean, 0.012, [0, 0, 0])
            path_strips(stream, "mean/hand/path", mean, [0, 0, 0])
            stream.send_columns(
                "mean/hand_sd",
                indexes=[rr.TimeColumn("t", duration=t)],
                columns=rr.Ellipsoids3D.columns(
                    centers=mean.reshape(-1, 3), half_sizes=np.maximum(sd, 1e-9).reshape(-1, 3)
                ).partition([n_hands] * n_steps),
            )
            for i, axis in enumerate(_axis_names(n_hands)):
                h, a = divmod(i, 3)
                scalars(stream, f"mean/hand/{axis}", t, mean[:, h, a])
                scalars(stream, f"mean/hand_sd/{axis}", t, sd[:, h, a])

            if L is not None:
                for r in range(L.shape[1]):
                    for c in range(L.shape[2]):
                        scalars(stream, f"gains/L/{r}_{c}", t_gain, L[:, r, c])
            stream.flush()
        finally:
            stream.disconnect()

    return atomic_write(path, write)


# --------------------------------------------------------------------------- reading


def _seconds(col) -> np.ndarray:
    """An index column as numbers: durations and timestamps in seconds, sequences as int."""
    import pyarrow as pa

    typ = col.type
    if pa.types.is_duration(typ) or pa.types.is_timestamp(typ):
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[typ.unit]
        return col.cast(pa.int64()).to_numpy(zero_copy_only=False) * scale
    return col.to_numpy(zero_copy_only=False)


def _rows(col) -> list:
    """One numpy array per row of a component column (list of component values); ``None``
    for null rows. Fixed-size lists (e.g. 3-vectors) become a trailing axis."""
    import pyarrow as pa

    if isinstance(col, pa.ChunkedArray):
        col = col.combine_chunks()
    if not (pa.types.is_list(col.type) or pa.types.is_large_list(col.type)):
        return [None if v is None else _array(v) for v in col.to_pylist()]
    offsets = col.offsets.to_numpy(zero_copy_only=False)
    valid = col.is_valid().to_numpy(zero_copy_only=False)
    inner = col.values
    shape: list[int] = []
    while pa.types.is_fixed_size_list(inner.type):
        shape.append(inner.type.list_size)
        inner = inner.flatten()
    try:
        if not (pa.types.is_integer(inner.type) or pa.types.is_floating(inner.type)
                or pa.types.is_boolean(inner.type)):
            raise TypeError(f"not numeric: {inner.type}")
        flat = inner.to_numpy(zero_copy_only=False)
        flat = flat.reshape((-1, *shape)) if shape else flat
        return [flat[offsets[i]:offsets[i + 1]] if valid[i] else None for i in range(len(col))]
    except (TypeError, ValueError, NotImplementedError):
        return [None if v is None else _array(v) for v in col.to_pylist()]


def _array(value) -> np.ndarray:
    """A Python row value as a numeric array where it is rectangular, else an object array."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        out = np.empty(len(value), dtype=object) if isinstance(value, list) else None
        if out is None:
            return np.asarray(value, dtype=object)
        out[:] = value
        return out


def _stack(rows: list) -> Any:
    if rows and all(r.shape == rows[0].shape for r in rows):
        return np.stack(rows)
    out = np.empty(len(rows), dtype=object)
    out[:] = rows
    return out


def read_recording(path, *, timeline: str = "t") -> dict[str, Any]:
    """Read the ``.rrd`` recording ``path`` back with rerun's chunk reader.

    Returns a dict with
        ``"application_id"``: the recording's application id;
        ``"entity_paths"``: set of entity paths that hold data, without the leading ``/``
        (``trials/0/hand``, ``trials/0/u/0``, ...; rerun's own ``__properties`` excluded);
        ``"timelines"``: set of time-line names;
        ``"scalars"``: {entity path: Series(t (n,) seconds, values (n,) or (n, k))} for every
        entity with ``Scalars`` on the time line ``timeline``, sorted by time;
        ``"components"``: {(entity path, component): Series} for every component, e.g.
        ``("trials/0/hand", "Points3D:positions")`` with values (n, n_hands, 3); static
        components have ``t`` None.
    """
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    recordings = reader.recordings()
    app_id = recordings[0].application_id if recordings else None
    parts: dict[tuple[str, str], list[tuple[np.ndarray | None, list]]] = {}
    timelines: set[str] = set()
    entities: set[str] = set()
    for chunk in reader.stream():
        entity = chunk.entity_path.lstrip("/")
        if entity.startswith("__"):
            continue
        timelines.update(chunk.timeline_names)
        if chunk.is_empty:
            continue
        batch = chunk.to_record_batch()
        times = None
        if not chunk.is_static:
            if timeline not in chunk.timeline_names:
                continue
            times = _seconds(batch.column(batch.schema.get_field_index(timeline)))
        for i, field in enumerate(batch.schema):
            meta = {k.decode(): v.decode() for k, v in (field.metadata or {}).items()}
            if meta.get("rerun:kind") != "data":
                continue
            component = meta.get("rerun:component", field.name)
            rows = _rows(batch.column(i))
            keep = [j for j, r in enumerate(rows) if r is not None]
            if not keep:
                continue
            entities.add(entity)
            tt = None if times is None else times[keep]
            parts.setdefault((entity, component), []).append((tt, [rows[j] for j in keep]))

    components: dict[tuple[str, str], Series] = {}
    for key, pieces in parts.items():
        temporal = [p for p in pieces if p[0] is not None]
        if temporal:
            tt = np.concatenate([p[0] for p in temporal])
            rows = [r for p in temporal for r in p[1]]
            order = np.argsort(tt, kind="stable")
            components[key] = Series(tt[order], _stack([rows[j] for j in order]))
        else:
            components[key] = Series(None, _stack(pieces[-1][1]))

    scalars = {}
    for (entity, component), series in components.items():
        if component == "Scalars:scalars" and series.t is not None:
            v = series.values
            if isinstance(v, np.ndarray) and v.dtype != object and v.ndim == 2 and v.shape[1] == 1:
                v = v[:, 0]
            scalars[entity] = Series(series.t, v)
    return {
        "application_id": app_id,
        "entity_paths": entities,
        "timelines": timelines,
        "scalars": scalars,
        "components": components,
    }
