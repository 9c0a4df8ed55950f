"""The atomic file writer under every result file: each file is written to a temporary name
in its folder, flushed to disk and renamed into place, so that it exists whole or not at all
(an interrupted run leaves no half file). :mod:`mjofc.tasks.outputs.results` builds result
folders on it and re-exports it."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["atomic_write", "write_json", "write_text", "save_figure", "save_npz", "save_trials", "to_jsonable",
           "fsync"]


def fsync(path, *, folder: bool = False) -> None:
    """Flush ``path`` (a file, or a folder's entries) to disk; a filesystem that cannot is skipped."""
    try:
        fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if folder else 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)``, flush tmp_path to disk, rename it to ``path`` (same folder,
    atomic on POSIX) and flush the folder, so that after a crash ``path`` is the old file or
    the whole new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are ordinary readable files
        fsync(tmp)
        os.replace(tmp, path)
        fsync(path.parent, folder=True)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


class _Refused(Exception):
    """A value :func:`to_jsonable` cannot write, with its key path (innermost key first)."""

    def __init__(self, error: type, message: str):
        super().__init__(message)
        self.error, self.message, self.path = error, message, []


def to_jsonable(value: Any) -> Any:
    """Numbers, lists and dicts for JSON; numpy scalars/arrays converted; NaN refused (the
    error names the key path of the value, e.g. ``metrics.a[2]``)."""
    try:
        return _jsonable(value)
    except _Refused as r:
        path = "".join(k if k.startswith("[") else f".{k}" for k in reversed(r.path)).lstrip(".")
        raise r.error(r.message.format(at=f" at {path}" if path else "")) from None


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            try:
                out[str(k)] = _jsonable(v)
            except _Refused as r:
                r.path.append(str(k))
                raise
        return out
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (list, tuple)):
        out = []
        for i, v in enumerate(value):
            try:
                out.append(_jsonable(v))
            except _Refused as r:
                r.path.append(f"[{i}]")
                raise
        return out
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        v = float(value)
        if not math.isfinite(v):
            raise _Refused(ValueError, f"refusing to write a non-finite number ({v}){{at}} to a result file; "
                                       "store None or a finite value there")
        return v
    if isinstance(value, str) or value is None:
        return value
    raise _Refused(TypeError, f"cannot write {type(value).__name__}{{at}} to JSON")


def write_json(path, data: dict) -> Path:
    text = json.dumps(to_jsonable(data), indent=2, sort_keys=False)
    return write_text(path, text + "\n")


def write_text(path, text: str) -> Path:
    def _w(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
    return atomic_write(path, _w)


def save_figure(fig, path, dpi: int = 130) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    def _w(tmp):
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=Path(path).suffix.lstrip(".") or "png")
    try:
        return atomic_write(path, _w)
    finally:
        plt.close(fig)


def save_npz(path, **arrays) -> Path:
    """Save arrays (and JSON-able metadata under ``meta``) to .npz atomically."""
    def _w(tmp):
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **arrays)
    return atomic_write(path, _w)


def save_trials(path, result) -> Path:
    """A closed-loop batch (:class:`mjofc.tasks.sim.closed_loop.ClosedLoopResult`) as one ``.npz``:
    every array of :meth:`~mjofc.tasks.sim.closed_loop.ClosedLoopResult.arrays` and the metadata
    as JSON under ``meta`` (atomically)."""
    return save_npz(path, **result.arrays(), meta=np.array(json.dumps(to_jsonable(result.meta))))


