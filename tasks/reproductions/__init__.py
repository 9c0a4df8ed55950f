"""The papers' reproductions, in a registry (as dm_control's suite registers its tasks).

A reproduction is a function ``fn(ctx) -> (metrics, claims)`` declared with
``@reproduction(name, title=..., source=..., trials=...)``. It builds → solves → simulates →
measures → plots through library calls, saves figures with ``ctx.save_figure``, and returns
named numbers (``metrics``) and the paper's claims evaluated on them (``claims``, a list of
:class:`Claim`). :func:`run` writes the folder ``OUT`` (figures and ``metrics.json``: metrics,
claims, parameters) whole or not at all: it replaces an earlier ``OUT`` only when the
reproduction has finished. Tests run the same functions at reduced trial counts and assert the
same claims.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..outputs.results import save_figure, write_json

__all__ = ["Claim", "Context", "Result", "reproduction", "names", "get", "run", "OUTPUTS"]

# what run writes into a reproduction's folder (name patterns); a folder holding anything else
# is refused rather than replaced
OUTPUTS = ("metrics.json", "*.png")


@dataclass(frozen=True)
class Claim:
    """A claim of the paper as a number: ``held`` is the check, ``detail`` the numbers behind it."""

    text: str
    held: bool
    detail: str = ""


@dataclass
class Context:
    """What a reproduction gets: output folder, trial count, seed, plant choice, figure saver."""

    out: Path
    trials: int
    seed: int
    plant: str = "linear"
    quick: bool = False
    figures: list = field(default_factory=list)

    def rng(self, stream: int = 0) -> np.random.Generator:
        """An independent generator per named stream, derived from the seed."""
        return np.random.default_rng([self.seed, stream])

    def save_figure(self, fig, name: str) -> Path:
        path = save_figure(fig, self.out / f"{name}.png")
        self.figures.append(path)
        return path


@dataclass(frozen=True)
class Reproduction:
    name: str
    title: str
    source: str
    trials: int
    fn: Callable
    plants: tuple = ("linear",)


@dataclass
class Result:
    name: str
    metrics: dict
    claims: list
    figures: list
    out: Path
    seconds: float

    @property
    def all_held(self) -> bool:
        return all(c.held for c in self.claims)


_REGISTRY: dict[str, Reproduction] = {}


def reproduction(name: str, *, title: str, source: str, trials: int, plants=("linear",)):
    """Register a reproduction function under ``name``."""
    def deco(fn):
        if name in _REGISTRY:
            raise ValueError(f"reproduction {name!r} registered twice")
        _REGISTRY[name] = Reproduction(name, title, source, trials, fn, tuple(plants))
        return fn
    return deco


def _load_all():
    """Import every module of this package: each registers its reproductions (no hand-kept list)."""
    for info in pkgutil.iter_modules(__path__):
        if not info.name.startswith("_"):
            importlib.import_module(f"{__name__}.{info.name}")


def names() -> list[str]:
    _load_all()
    return sorted(_REGISTRY)


def get(name: str) -> Reproduction:
    _load_all()
    if name not in _REGISTRY:
        raise ValueError(f"unknown reproduction {name!r}; known: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name]


def run(name: str, out, *, trials: int | None = None, seed: int = 0, plant: str = "linear",
        quick: bool = False) -> Result:
    """Run one reproduction; write its figures and ``out/metrics.json``; return the result.

    The files are written to a fresh folder that replaces ``out`` when all are written
    (:class:`~mjofc.tasks.outputs.results.StagedFolder`): a failure leaves an earlier ``out`` as it was."""
    from ..outputs.results import StagedFolder

    rep = get(name)
    if plant not in rep.plants:
        raise ValueError(f"reproduction {name!r} runs on plants {', '.join(rep.plants)}; got {plant!r}")
    if trials is not None and (not isinstance(trials, (int, np.integer)) or trials < 2):
        raise ValueError(f"trials must be an integer >= 2; got {trials!r}")
    out = Path(out)
    with StagedFolder(out, OUTPUTS) as stage:  # checks ``out`` before anything runs
        ctx = Context(out=stage.folder, trials=int(trials or rep.trials), seed=int(seed), plant=plant, quick=quick)
        t0 = time.perf_counter()
        metrics, claims = rep.fn(ctx)
        seconds = time.perf_counter() - t0
        write_json(stage.folder / "metrics.json", {
            "reproduction": name, "title": rep.title, "source": rep.source,
            "trials": ctx.trials, "seed": ctx.seed, "plant": plant,
            "metrics": metrics,
            "claims": [{"text": c.text, "held": c.held, "detail": c.detail} for c in claims],
            "figures": [p.name for p in ctx.figures], "seconds": round(seconds, 2),
        })
    figures = [out / p.relative_to(stage.folder) for p in ctx.figures]  # where they are now
    return Result(name, metrics, claims, figures, out, seconds)
