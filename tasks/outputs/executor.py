"""One small executor for parameter sweeps: local processes by default.

Sweeps call ``run_map(fn, items)``; swapping the executor (a cluster's ``concurrent.futures``
compatible pool, say) changes nothing else. ``fn`` must be a module-level function (picklable);
results keep the order of ``items``. Each item carries its own seed, so the numbers do not depend
on how the work is split.
"""

from __future__ import annotations

import os
import sys
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import Callable, Iterable, Sequence

__all__ = ["run_map", "progress"]


def progress(iterable: Iterable, total: int, label: str = "", stream=None):
    """Yield from ``iterable``, drawing a one-line progress bar on stderr when it is a terminal."""
    stream = sys.stderr if stream is None else stream
    show = total > 1 and hasattr(stream, "isatty") and stream.isatty()
    for i, item in enumerate(iterable, 1):
        if show:
            filled = int(30 * i / total)
            stream.write(f"\r{label} [{'#' * filled}{'.' * (30 - filled)}] {i}/{total}")
            stream.flush()
        yield item
    if show:
        stream.write("\n")


def run_map(fn: Callable, items: Sequence, *, processes: int | None = None,
            executor: Executor | None = None, label: str = "sweep") -> list:
    """``[fn(item) for item in items]``, in parallel on local processes (or ``executor``).

    ``processes`` defaults to the environment variable ``MJOFC_PROCESSES`` or the number of CPUs;
    1 runs in this process (no pool), which is what tests use.
    """
    items = list(items)
    if processes is None:
        processes = int(os.environ.get("MJOFC_PROCESSES", os.cpu_count() or 1))
    if executor is None and (processes <= 1 or len(items) <= 1):
        return list(progress(map(fn, items), len(items), label))
    own = executor is None
    pool = executor or ProcessPoolExecutor(max_workers=min(processes, len(items)))
    try:
        return list(progress(pool.map(fn, items), len(items), label))
    finally:
        if own:
            pool.shutdown()
