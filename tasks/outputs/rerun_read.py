"""Reading a Rerun recording (``.rrd``) back with rerun's own chunk reader
(``rerun.chunk.RrdReader``): :func:`read_recording` gives every entity's components as arrays
over the time line, for tests and for analyses of a recording written by
:func:`mjofc.tasks.outputs.rerun_log.log_trials`."""

from __future__ import annotations

import os
import re
from typing import Any, NamedTuple

import numpy as np

__all__ = ["read_recording", "Series", "entity_name"]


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
        (``trials/0/hand``, ``trials/0/u/left_shoulder``, ...; rerun's own ``__properties`` excluded);
        ``"timelines"``: set of time-line names;
        ``"scalars"``: {entity path: Series(t (n,) seconds, values (n,) or (n, k))} for every
        entity with ``Scalars`` on the time line ``timeline``, sorted by time;
        ``"components"``: {(entity path, component): Series} for every component, e.g.
        ``("trials/0/hand", "Points3D:positions")`` with values (n, n_hands, 3); static
        components have ``t`` None.
    """
    from rerun.chunk import RrdReader

    reader = RrdReader(os.fspath(path))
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
