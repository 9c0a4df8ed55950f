"""How a ``mjofc`` command ends: every error is one line on stderr and an exit status.

========  ===========================================================================
status    meaning
========  ===========================================================================
0         done (a reproduction: every judged paper claim and check held, every departure
          measured within its recorded range)
1         a paper claim or check of a reproduction failed, or a departure left its
          recorded range (everything is still written)
2         bad input, found before anything runs: a usage error, an option value, a
          destination that is refused, a data file that cannot be read, an environment
          variable (:class:`~mjofc.controllers.errors.BadInput`, or a ValueError /
          KeyError / OSError raised while the input is checked)
3         a runtime failure: a simulation that diverged or a run that is not valid, no
          convergence, a video that could not be rendered (the other results are
          written), not enough memory, a full disk
          (:class:`~mjofc.controllers.errors.RuntimeFailure`, or an OSError / MemoryError
          raised while running)
4         an internal error: a bug of mjofc. One line saying so; the traceback goes to
          ``mjofc-error.log`` in the output folder (or the temporary folder), or to
          stderr with ``MJOFC_DEBUG=1``
130, 143  stopped by Ctrl-C (SIGINT) or SIGTERM: "stopped; earlier results kept"; what
          was half written is removed on the way out
========  ===========================================================================

An exception counts as raised "while running" when it escapes a
:func:`~mjofc.controllers.errors.run_phase` block (the closed loop, a reproduction's body, the
stiffness fit); before that, the input is being checked.
"""

from __future__ import annotations

import os
import signal
import sys
import tempfile
import threading
import traceback
from pathlib import Path

from mjofc.controllers.errors import BadInput, RuntimeFailure, Terminated, during_run

__all__ = ["EXIT_STATUS", "EXIT_HELP", "LOG_NAME", "run_command", "run_status", "report", "set_aside_invalid_gl",
           "check_gl_for_rendering"]

PROG = "mjofc"
EXIT_STATUS = {"done": 0, "claim failed": 1, "bad input": 2, "runtime failure": 3, "internal error": 4,
               "stopped (Ctrl-C)": 130, "stopped (SIGTERM)": 143}
EXIT_HELP = ("Exit status: 0 done; 1 a paper claim or check failed, or a departure left its recorded range "
             "(everything still written); 2 bad "
             "input (usage, option values, refused destinations, unreadable files), found before anything runs; "
             "3 runtime failure (diverged or invalid run, no convergence, video not rendered, not enough memory); "
             "4 internal error, a bug (traceback in OUT/mjofc-error.log, or on stderr with MJOFC_DEBUG=1); "
             "130/143 stopped by Ctrl-C/SIGTERM (earlier results kept). A results folder is replaced only when "
             "mjofc wrote it: its .mjofc-manifest.json lists exactly what is in it; anything else is refused.")
LOG_NAME = "mjofc-error.log"
# the MUJOCO_GL values MuJoCo accepts (mujoco/rendering/classic/gl_context.py, all platforms)
_GL_VALUES = ("", "disable", "disabled", "off", "false", "0", "enable", "enabled", "on", "true", "1", "glfw",
              "glx", "egl", "osmesa", "wgl", "cgl")
_invalid_gl: list = []  # a MUJOCO_GL value MuJoCo would refuse, set aside for the commands that do not render


def set_aside_invalid_gl() -> None:
    """A MUJOCO_GL that MuJoCo refuses breaks every import of mujoco, ``--help`` included: set it
    aside (rendering off) for the commands that do not render; :func:`check_gl_for_rendering`
    names it to those that do."""
    value = os.environ.get("MUJOCO_GL")
    if value is not None and value.lower().strip() not in _GL_VALUES:
        _invalid_gl[:] = [value]
        os.environ["MUJOCO_GL"] = "disable"


def check_gl_for_rendering(renders: bool) -> None:
    """A command that renders: refuse a MUJOCO_GL value MuJoCo does not know, before anything runs."""
    if renders and _invalid_gl:
        raise BadInput(f"MUJOCO_GL={_invalid_gl[0]!r} is not an OpenGL backend MuJoCo knows; set it to egl or "
                       "osmesa (headless) or glfw, or unset it")


def _check_environment(args) -> None:
    """Environment variables the command reads, checked before anything runs."""
    value = os.environ.get("MJOFC_PROCESSES")
    if value is not None and getattr(args, "command", None) in ("reproduce", "sweep"):
        if not (value.strip().isdigit() and int(value) >= 1):
            raise BadInput(f"the environment variable MJOFC_PROCESSES must be a positive integer (worker "
                           f"processes); got {value!r}")


def _one_line(exc: BaseException) -> str:
    message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
    return " ".join(str(message).split()) or type(exc).__name__


def _runtime_failure(exc: BaseException) -> bool:
    from mjofc.controllers.lqg import ConvergenceError

    return isinstance(exc, (RuntimeFailure, ConvergenceError, MemoryError)) or (
        isinstance(exc, OSError) and during_run(exc))


def _output_folder(args) -> Path | None:
    out = getattr(args, "out", None)
    if out is None and getattr(args, "command", None) == "run":
        out = Path("out") / args.task
    return None if out is None else Path(out)


def _log_bug(exc: BaseException, args) -> str:
    """Write the traceback of an internal error to :data:`LOG_NAME` in the output folder
    (recorded in its manifest, so the folder stays mjofc's), else to the temporary folder;
    returns where."""
    from mjofc.tasks.outputs.results import write_owned

    text = "".join(traceback.format_exception(exc))
    out = _output_folder(args)
    if out is not None:
        try:
            return str(write_owned(out, {LOG_NAME: text})[0])
        except Exception:  # noqa: BLE001 - not writable there (or not ours): the temporary folder
            pass
    path = Path(tempfile.gettempdir()) / f"mjofc-error-{os.getpid()}.log"
    try:
        path.write_text(text, encoding="utf-8")
    except OSError:
        return "nowhere (set MJOFC_DEBUG=1 to see it)"
    return str(path)


def report(exc: Exception, args) -> int:
    """Print one line on stderr for ``exc``; return its exit status (see the module docstring)."""
    if isinstance(exc, BadInput) or (not during_run(exc) and isinstance(exc, (ValueError, KeyError, OSError))):
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    if _runtime_failure(exc):
        what = "not enough memory: " if isinstance(exc, MemoryError) else ""
        print(f"{PROG}: error: {what}{_one_line(exc)}", file=sys.stderr)
        return 3
    debug = os.environ.get("MJOFC_DEBUG", "").strip() not in ("", "0")
    where = "below" if debug else f"in {_log_bug(exc, args)}"
    print(f"{PROG}: error: internal error, a bug of mjofc ({type(exc).__name__}: {_one_line(exc)}); "
          f"the traceback is {where}", file=sys.stderr)
    if debug:
        traceback.print_exception(exc)
    return 4


def run_status(metrics: dict, out, video) -> int:
    """The exit status of a finished ``mjofc run``: 3, with one line on stderr each, when the run
    is not valid (``metrics["valid"]`` false) or its video could not be rendered; else 0."""
    status = 0
    if not metrics.get("valid", True):
        print(f"{PROG}: error: the run is not valid (written with \"valid\": false to {Path(out) / 'metrics.json'}): "
              f"{metrics['invalid_reason']}", file=sys.stderr)
        status = 3
    if metrics.get("video_error"):
        print(f"{PROG}: error: the video {str(video)!r} could not be rendered ({metrics['video_error']}); "
              "the other results are written", file=sys.stderr)
        status = 3
    return status


def _terminate(signum, frame):
    raise Terminated(f"stopped by signal {signum}")


def run_command(func, args) -> int:
    """``func(args)`` as a command: its exit status, every error reported as one line
    (:func:`report`), SIGTERM unwinding like Ctrl-C while it runs."""
    main_thread = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        _check_environment(args)
        return int(func(args))
    except KeyboardInterrupt as exc:  # what was half written was removed on the way out
        print(f"{PROG}: stopped; earlier results kept", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
    except Exception as exc:  # noqa: BLE001 - every error is one line and an exit status
        return report(exc, args)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, old)
