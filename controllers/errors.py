"""The errors mjofc raises on purpose, by what the user can do about them.

They live in the lowest layer so that every layer may raise them; the command line
(:mod:`mjofc.scripts.cli`) turns each kind into its exit status:

* :class:`BadInput` (a ``ValueError``): an argument, option, file or environment setting that
  cannot work, found before (or instead of) doing the work. Exit status 2.
* :class:`TooLarge` (a :class:`BadInput`): a request that needs more memory than the machine
  has; the message says how much it would need. Exit status 2.
* :class:`RuntimeFailure` (a ``RuntimeError``): valid input whose computation could not
  finish or is not valid (a simulation that diverged, a video that could not be rendered).
  Exit status 3.

Anything else escaping a command is a bug of mjofc, reported as such (exit status 4).
:class:`Terminated` (a ``KeyboardInterrupt``) is SIGTERM turned into an exception, so that
half-written results are removed on the way out.
"""

from __future__ import annotations

import contextlib
import os

__all__ = ["MjofcError", "BadInput", "TooLarge", "RuntimeFailure", "Terminated", "run_phase", "during_run",
           "available_memory", "check_memory", "format_bytes"]


class MjofcError(Exception):
    """Base of the errors mjofc raises on purpose."""


class BadInput(MjofcError, ValueError):
    """An input that cannot work, named with what was expected (exit status 2)."""


class TooLarge(BadInput):
    """A request that needs more memory than is available (exit status 2)."""


class RuntimeFailure(MjofcError, RuntimeError):
    """Valid input whose computation failed or is not valid (exit status 3)."""


class Terminated(KeyboardInterrupt):
    """The process was asked to stop (SIGTERM): unwinds like Ctrl-C, so that what is half
    written is removed on the way out (exit status 143)."""


@contextlib.contextmanager
def run_phase():
    """Mark what escapes the block as raised while running, after the input was checked: the
    command line then reports a ``ValueError`` or ``KeyError`` from it as a bug, an ``OSError``
    or ``MemoryError`` as a runtime failure, never as bad input (:class:`BadInput` keeps its
    meaning). The exception itself passes unchanged."""
    try:
        yield
    except BaseException as exc:
        try:
            exc.mjofc_during_run = True
        except AttributeError:  # an exception type without a __dict__
            pass
        raise


def during_run(exc: BaseException) -> bool:
    """Whether ``exc`` escaped a :func:`run_phase` block."""
    return bool(getattr(exc, "mjofc_during_run", False))


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text: ``1.5 GB``, ``640 MB``, ``12 kB``."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if abs(n) >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def available_memory() -> int | None:
    """Bytes this process may still allocate: the smaller of the kernel's ``MemAvailable`` and
    the room left under a cgroup (v2 or v1) memory limit; None where neither can be read."""
    found = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                          "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit, encoding="ascii") as f:
                text = f.read().strip()
            with open(usage, encoding="ascii") as f:
                used = int(f.read().strip())
        except (OSError, ValueError):
            continue
        if text.isdigit() and int(text) < 1 << 60:  # "max" or a huge number: no limit
            found.append(max(int(text) - used, 0))
    if not found and hasattr(os, "sysconf"):
        try:
            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError):
            pass
    return min(found) if found else None


def check_memory(need: float, what: str, advice: str) -> None:
    """Raise :class:`TooLarge` when ``need`` bytes exceed the available memory, e.g. "100000
    trials of 51 steps would need about 93 GB of memory; 22 GB are available; {advice}"."""
    free = available_memory()
    if free is not None and need > free:
        raise TooLarge(f"{what} would need about {format_bytes(need)} of memory; {format_bytes(free)} "
                       f"are available; {advice}")
