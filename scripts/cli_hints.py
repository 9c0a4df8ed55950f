"""Hints for a mistyped ``mjofc`` command line: the closest known name (difflib's "did you mean"),
a task option written as a flag (``--field_gain 13`` -> ``--opt field_gain=13``), and the check of
a task's name and options before anything runs."""

from __future__ import annotations

import argparse
import difflib

from mjofc.controllers.errors import BadInput

__all__ = ["did_you_mean", "unrecognized_hint", "check_task"]


def did_you_mean(word: str, known) -> str:
    """``"did you mean 'x'? "`` for the closest of ``known`` to ``word``, else ``""``."""
    close = difflib.get_close_matches(word, [str(k) for k in known], n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}? " if close else ""


def _command(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.ArgumentParser | None:
    """The parser of the subcommand named in ``argv`` (``run`` of ``mjofc run ...``)."""
    commands = next((a.choices for a in parser._actions if isinstance(a, argparse._SubParsersAction)), {})
    return next((commands[w] for w in argv if w in commands), None)


def _flag_hint(words: list[str], command: argparse.ArgumentParser | None) -> str | None:
    """For an unknown ``--name [value]`` among ``words``: the command's own flag it resembles
    (``--trails`` -> ``--trials``), else, for a command with ``--opt``, the task option."""
    if command is None:
        return None
    flags = [s for a in command._actions for s in a.option_strings if s.startswith("--")]
    for i, word in enumerate(words):
        if not word.startswith("--") or len(word) < 3:
            continue
        name, eq, value = word[2:].partition("=")
        if not eq and i + 1 < len(words) and not words[i + 1].startswith("-"):
            value = words[i + 1]
        close = difflib.get_close_matches(f"--{name}", flags, n=1, cutoff=0.75)
        if close:
            return f" (did you mean {close[0]}? see '{command.prog} --help')"
        option = name.replace("-", "_")
        if "--opt" in flags and option.isidentifier():
            return (f" (task options go after --opt, e.g. --opt {option}={value or 'VALUE'}; see "
                    f"'{command.prog} --help' and 'mjofc list')")
    return None


def unrecognized_hint(message: str, parser: argparse.ArgumentParser, argv: list[str]) -> str | None:
    """The hint appended to argparse's ``unrecognized arguments: ...`` ``message`` of the command
    line ``argv``, or None: a flag it resembles, a task option written as a flag or without
    ``--opt`` (``mjofc run TASK field_gain=13``)."""
    if not message.startswith("unrecognized arguments:"):
        return None
    words = message.split(":", 1)[1].split()
    flag = _flag_hint(words, _command(parser, argv))
    if flag:
        return flag
    options = [w for w in words if "=" in w and not w.startswith("-")]
    if options:
        return f" (task options go after --opt, e.g. --opt {options[0]}; see 'mjofc run --help' and 'mjofc list')"
    return None


def check_task(name: str, options) -> None:
    """A :class:`~mjofc.controllers.errors.BadInput` naming the closest known name for an unknown
    task or task option (``seed`` is left to ``run_task``, which says how trials are seeded)."""
    import inspect

    from mjofc.tasks.envs import registry

    known = registry.names()
    if name not in known:
        raise BadInput(f"unknown task {name!r}; {did_you_mean(name, known)}known: {', '.join(known)}")
    entry = registry.get(name)
    if any(p.kind is p.VAR_KEYWORD for p in inspect.signature(entry.factory).parameters.values()):
        return
    accepted = [k for k in entry.options if k != "seed"]
    unknown = [k for k in options if k not in accepted and k != "seed"]
    if unknown:
        raise BadInput(f"task {name!r} got an unknown option ({', '.join(map(repr, unknown))}); "
                       f"{did_you_mean(unknown[0], accepted)}its options: {', '.join(accepted)}")
