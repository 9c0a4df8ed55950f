"""The one writer of result files: each file is written to a temporary name and renamed into
place, so a result file exists whole or not at all (an interrupted run leaves no half file);
a result folder likewise (:class:`StagedFolder`: written beside it, swapped in at the end)."""

from __future__ import annotations

import fnmatch
import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["atomic_write", "write_json", "write_text", "save_figure", "save_npz", "save_trials", "to_jsonable",
           "check_output_folder", "check_creatable", "StagedFolder"]


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` then rename tmp_path to ``path`` (same folder, atomic on POSIX)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are ordinary readable files
        os.replace(tmp, path)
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


# --- result folders: replaced whole or not at all ------------------------------------------
def _first_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_creatable(label: str, path: Path, what: str) -> None:
    """The folders above ``path`` exist or can be made: no file in the way, writable."""
    above = _first_existing(Path(path).parent)
    if not above.is_dir():
        raise ValueError(f"{label} {str(path)!r}: {str(above)!r} is a file, not a folder; give a {what} "
                         "in a folder")
    if not os.access(above, os.W_OK | os.X_OK):
        raise ValueError(f"{label} {str(path)!r}: cannot write to folder {str(above)!r} (permission denied); "
                         f"give a {what} in a writable folder")


def _foreign(folder: Path, outputs) -> list[str]:
    """Entries of ``folder`` that match none of ``outputs`` (nor their atomic-write temporaries);
    a subfolder (e.g. of a video written inside the results) counts by its own entries."""
    patterns = list(outputs) + [f".{p}.*" for p in outputs]
    bad = []
    for e in os.scandir(folder):
        if e.is_dir(follow_symlinks=False):
            bad += [f"{e.name}/{n}" for n in _foreign(Path(e.path), outputs)]
        elif not (e.is_file(follow_symlinks=False) and any(fnmatch.fnmatchcase(e.name, p) for p in patterns)):
            bad.append(e.name)
    return sorted(bad)


def check_output_folder(out, outputs, *, label: str = "out") -> Path:
    """Check that folder ``out`` can be written whole (replaced as one): absent, or a folder that
    holds only files named like ``outputs`` (an earlier run's results, which it replaces), with
    writable folders above it. Raises ValueError naming ``label``; returns ``out`` as a Path."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{label} {str(out)!r} exists and is not a folder; give a folder name")
    check_creatable(label, out, "folder")
    if out.is_dir():
        real, here = Path(os.path.realpath(out)), Path(os.path.realpath(os.getcwd()))
        if real == here or real in here.parents or real == real.parent:
            raise ValueError(f"{label} {str(out)!r} is the current folder or one above it; the results folder "
                             "is replaced as a whole, so give a folder of its own (e.g. out/NAME)")
        foreign = _foreign(real, outputs)
        if foreign:
            shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
            raise ValueError(f"{label} {str(out)!r} holds files that are not results of this command ({shown}); "
                             "the folder is replaced as a whole, so move them away or give another folder")
    return out


class StagedFolder:
    """Write the result folder ``out`` whole or not at all.

    Files are written under :attr:`folder`, a fresh hidden sibling of ``out``; :meth:`path` maps
    a final path to where it is written now (inside the staging folder, or for a file outside
    ``out`` a temporary name beside it). :meth:`commit` renames the outside files into place,
    moves the earlier ``out`` aside, renames the staging folder to ``out`` and deletes the earlier
    folder. As a context manager it commits on success; on an error (before the commit) it
    removes what it wrote and leaves ``out`` (and every outside file) as it was.
    """

    def __init__(self, out, outputs, *, label: str = "out"):
        self.out = check_output_folder(out, outputs, label=label)
        self.outputs, self.label = tuple(outputs), label
        self._real = Path(os.path.realpath(self.out))  # a link to a folder: replace the folder it names
        self._real.parent.mkdir(parents=True, exist_ok=True)
        self.folder = Path(tempfile.mkdtemp(prefix=f".{self._real.name}.", suffix=".new", dir=self._real.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.folder, 0o777 & ~umask)  # mkdtemp makes 0700; results are ordinary folders
        self._outside: list[tuple[Path, Path]] = []  # (temporary, final) files outside the folder
        self.done = False

    def path(self, final) -> Path:
        """Where to write the file whose final place is ``final`` (its parents are made)."""
        final = Path(final)
        try:
            rel = Path(os.path.abspath(final)).relative_to(os.path.abspath(self.out))
        except ValueError:
            rel = None
        if rel is not None and rel.parts:
            staged = self.folder / rel
            staged.parent.mkdir(parents=True, exist_ok=True)
            return staged
        final.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=final.suffix, dir=final.parent)
        os.close(fd)
        self._outside.append((Path(tmp), final))
        return Path(tmp)

    def commit(self) -> Path:
        """Put everything in place (see the class); returns ``out``."""
        if self._real.exists():  # re-check: files may have been added while this ran
            foreign = _foreign(self._real, self.outputs)
            if foreign:
                raise ValueError(f"{self.label} {str(self.out)!r} now holds files that are not results of this "
                                 f"command ({', '.join(foreign[:5])}); nothing was replaced")
        for tmp, final in self._outside:
            os.replace(tmp, final)
        self._outside = []
        trash = Path(tempfile.mkdtemp(prefix=f".{self._real.name}.", suffix=".old", dir=self._real.parent))
        aside = trash / self._real.name
        moved = False
        try:
            if self._real.exists():
                os.rename(self._real, aside)
                moved = True
            os.rename(self.folder, self._real)
        except BaseException:
            if moved:
                os.rename(aside, self._real)  # put the earlier folder back
            os.rmdir(trash)
            raise
        self.done = True
        shutil.rmtree(trash, ignore_errors=True)
        return self.out

    def discard(self) -> None:
        """Remove what was written (the staging folder and temporary outside files)."""
        for tmp, _ in self._outside:
            if tmp.exists():
                tmp.unlink()
        self._outside = []
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> "StagedFolder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            try:
                self.commit()
            finally:
                if not self.done:
                    self.discard()
        else:
            self.discard()
