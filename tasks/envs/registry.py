"""The task registry: ``@register(name, tags=...)`` adds an environment factory; :func:`load`
builds one, :func:`names` lists them (dm_control's ``suite`` pattern, no hand-kept lists)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

__all__ = ["register", "names", "get", "load", "TaskEntry"]


@dataclass(frozen=True)
class TaskEntry:
    name: str
    factory: Callable
    tags: tuple
    title: str


_TASKS: dict[str, TaskEntry] = {}


def register(name: str, *, tags=(), title: str = ""):
    def deco(factory):
        if name in _TASKS:
            raise ValueError(f"task {name!r} registered twice")
        _TASKS[name] = TaskEntry(name, factory, tuple(tags), title or (factory.__doc__ or "").strip().splitlines()[0])
        return factory
    return deco


def _load_all():
    importlib.import_module(f"{__package__}.suite")


def names(tag: str | None = None) -> list[str]:
    _load_all()
    return sorted(n for n, e in _TASKS.items() if tag is None or tag in e.tags)


def get(name: str) -> TaskEntry:
    _load_all()
    if name not in _TASKS:
        raise ValueError(f"unknown task {name!r}; known: {', '.join(sorted(_TASKS))}")
    return _TASKS[name]


def load(name: str, **options):
    """The dm-control environment of task ``name`` built with ``options`` (see each task's doc)."""
    import inspect

    entry = get(name)
    accepted = inspect.signature(entry.factory).parameters
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in accepted.values())
    unknown = [] if open_ended else [k for k in options if k not in accepted]
    if unknown:
        raise ValueError(f"task {name!r} got an unknown option ({', '.join(map(repr, unknown))}); "
                         f"its options: {', '.join(accepted)}")
    try:
        return entry.factory(**options)
    except TypeError as exc:
        # a value of the wrong type that no check caught (e.g. a string where a number goes):
        # a ValueError naming the task, the options given and their defaults
        given = ", ".join(f"{k}={v!r}" for k, v in options.items()) or "none"
        defaults = ", ".join(f"{k}={p.default!r}" for k, p in accepted.items())
        raise ValueError(f"task {name!r}: an option has a value of the wrong type ({exc}); options given: "
                         f"{given}; the defaults show each option's type: {defaults}") from exc
