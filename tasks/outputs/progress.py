"""Progress on a terminal: the named stages of a run (:func:`stage`) and the switch that silences
every progress display (:func:`set_quiet`, the command line's ``--quiet``).

Progress goes to stderr through tqdm, and only when stderr is a terminal: redirected output,
logs and tests see nothing. Bars over items (sweep points, video frames, recorded trials) are
:func:`mjofc.tasks.outputs.executor.progress`; a stage is one line naming what runs, with its
elapsed time refreshed once a second by a timer thread, so that a step without items of its own
(solving, simulating the batch) shows that it is alive without adding work to its loop.
"""

from __future__ import annotations

import contextlib
import sys
import threading

__all__ = ["set_quiet", "is_quiet", "shown", "stage"]

_QUIET = False
#: Seconds between two refreshes of a stage's elapsed time.
REFRESH_S = 1.0


def set_quiet(quiet: bool) -> None:
    """Silence (``True``) or allow (``False``) every progress display of this process."""
    global _QUIET
    _QUIET = bool(quiet)


def is_quiet() -> bool:
    return _QUIET


def shown(stream=None) -> bool:
    """Whether progress is displayed on ``stream`` (default stderr): not quiet, and a terminal."""
    stream = sys.stderr if stream is None else stream
    if _QUIET:
        return False
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


@contextlib.contextmanager
def stage(label: str, stream=None):
    """Show ``label`` (e.g. ``"simulating 200 trials"``) with its elapsed time while the block
    runs; the line is cleared when the block ends. Nothing is shown off a terminal."""
    if not shown(stream):
        yield
        return
    from tqdm import tqdm

    stream = sys.stderr if stream is None else stream
    bar = tqdm(total=None, desc=label, file=stream, leave=False, bar_format="{desc} ... {elapsed}",
               dynamic_ncols=True)
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(REFRESH_S):
            bar.refresh()

    timer = threading.Thread(target=tick, name="mjofc-progress", daemon=True)
    timer.start()
    try:
        yield
    finally:
        stop.set()
        timer.join()
        bar.close()
