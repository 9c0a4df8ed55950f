"""The papers' reproductions, in a registry (as dm_control's suite registers its tasks).

A reproduction is a function ``fn(ctx) -> (metrics, claims)`` declared with
``@reproduction(name, title=..., source=..., trials=...)``. It builds → solves → simulates →
measures → plots through library calls, saves figures with ``ctx.save_figure``, and returns
named numbers (``metrics``) and the paper's claims evaluated on them (``claims``, a list of
:class:`Claim`). :func:`run` writes the folder ``OUT`` (figures and ``metrics.json``: metrics,
claims, parameters) whole or not at all: it replaces an earlier ``OUT`` only when the
reproduction has finished. Tests run the same functions at reduced trial counts and assert the
same claims.

A run at fewer trials than the reproduction's stated minimum (``min_trials=`` of
:func:`reproduction`; by default a tenth of its own trial count, at least 10, and 1 for a
reproduction of one deterministic trial) is not judged: its numbers and claims are written as
computed, with ``"judged": false``, and the command line reports its claims as "not judged"
rather than held or failed.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ...controllers.errors import run_phase
from ..outputs.results import save_figure, write_json

__all__ = ["Claim", "KINDS", "paper", "check", "departure", "tally", "summary_line", "Context", "Result", "reproduction", "names", "get", "run", "OUTPUTS"]

# what run writes into a reproduction's folder (name patterns); a folder holding anything else
# is refused rather than replaced
OUTPUTS = ("metrics.json", "*.png")


KINDS = ("paper", "check", "departure")


@dataclass(frozen=True)
class Claim:
    """A claim as a number: ``held`` is the check, ``detail`` the numbers behind it.

    ``kind`` says what a "held" means:

    * ``"paper"`` — a statement of the paper. ``quote`` is the sentence of the seed text it
      tests (verbatim, short) and ``where`` where it stands (figure, section); ``criterion`` is
      the threshold's source: a number the paper gives, or a stated statistical criterion.
    * ``"check"`` — a property that holds by construction or by the software (exact zeros of a
      block-diagonal gain, a cache property, a fit to data simulated by the same model). Reported,
      never counted as a reproduced claim.
    * ``"departure"`` — a paper claim that does not come out here. ``held`` is still the paper's
      claim evaluated every run; ``reason`` says why it departs (with the sensitivity runs as
      evidence), ``measured`` is the number the claim turns on and ``expected`` its recorded
      range ``(low, high)``: a run is as recorded when ``measured`` lies in it, so a regression
      of a documented departure still fails the run.
    """

    text: str
    held: bool
    detail: str = ""
    kind: str = "paper"
    quote: str = ""
    where: str = ""
    criterion: str = ""
    reason: str = ""
    measured: float | None = None
    expected: tuple | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"claim kind must be one of {KINDS}; got {self.kind!r}")
        if self.kind == "departure" and (self.measured is None or self.expected is None or not self.reason):
            raise ValueError(f"departure {self.text!r} needs reason, measured and expected (low, high)")

    @property
    def as_recorded(self) -> bool:
        """A departure whose measured value lies in its recorded range (always True otherwise)."""
        if self.kind != "departure":
            return True
        lo, hi = self.expected
        return bool(lo <= self.measured <= hi)

    @property
    def ok(self) -> bool:
        """What the run's exit status turns on: a paper claim or check held, a departure as recorded."""
        return self.as_recorded if self.kind == "departure" else bool(self.held)

    def to_dict(self) -> dict:
        d = {"text": self.text, "kind": self.kind, "held": self.held, "detail": self.detail}
        for key in ("quote", "where", "criterion", "reason"):
            if getattr(self, key):
                d[key] = getattr(self, key)
        if self.kind == "departure":
            d.update(measured=self.measured, expected=list(self.expected), as_recorded=self.as_recorded)
        return d


def paper(text: str, held: bool, detail: str = "", *, quote: str, where: str, criterion: str) -> Claim:
    """A claim of the paper (see :class:`Claim`)."""
    return Claim(text, bool(held), detail, "paper", quote=quote, where=where, criterion=criterion)


def check(text: str, held: bool, detail: str = "") -> Claim:
    """A property that holds by construction (see :class:`Claim`)."""
    return Claim(text, bool(held), detail, "check")


def departure(text: str, held: bool, detail: str = "", *, quote: str, where: str, reason: str,
              measured: float, expected: tuple) -> Claim:
    """A paper claim that does not come out, with its reason and recorded range (see :class:`Claim`)."""
    return Claim(text, bool(held), detail, "departure", quote=quote, where=where, reason=reason,
                 measured=float(measured), expected=(float(expected[0]), float(expected[1])))


def tally(claims) -> dict:
    """Counts for the summary line "paper claims held k/n, departures d, checks c/c"."""
    kinds = {k: [c for c in claims if c.kind == k] for k in KINDS}
    return {"paper_held": sum(c.held for c in kinds["paper"]), "paper": len(kinds["paper"]),
            "departures": len(kinds["departure"]),
            "departures_as_recorded": sum(c.as_recorded for c in kinds["departure"]),
            "checks_held": sum(c.held for c in kinds["check"]), "checks": len(kinds["check"])}


def summary_line(claims) -> str:
    """``paper claims held k/n, departures d (as recorded e/d), checks c/c``."""
    t = tally(claims)
    return (f"paper claims held {t['paper_held']}/{t['paper']}, departures {t['departures']} "
            f"(as recorded {t['departures_as_recorded']}/{t['departures']}), "
            f"checks {t['checks_held']}/{t['checks']}")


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
    min_trials: int | None = None

    @property
    def minimum_trials(self) -> int:
        """The fewest trials its claims are judged from (see the module docstring)."""
        if self.min_trials is not None:
            return int(self.min_trials)
        return 1 if self.trials <= 1 else max(10, self.trials // 10)


@dataclass
class Result:
    name: str
    metrics: dict
    claims: list
    figures: list
    out: Path
    seconds: float
    judged: bool = True  # False: fewer trials than the reproduction's minimum; claims not judged

    @property
    def all_held(self) -> bool:
        """Every paper claim and check held and every departure measured as recorded."""
        return all(c.ok for c in self.claims)


_REGISTRY: dict[str, Reproduction] = {}


def reproduction(name: str, *, title: str, source: str, trials: int, plants=("linear",),
                 min_trials: int | None = None):
    """Register a reproduction function under ``name`` (``min_trials``: see the module docstring)."""
    def deco(fn):
        if name in _REGISTRY:
            raise ValueError(f"reproduction {name!r} registered twice")
        _REGISTRY[name] = Reproduction(name, title, source, trials, fn, tuple(plants), min_trials)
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
        with run_phase():  # the input is checked: what fails from here on is not bad input
            metrics, claims = rep.fn(ctx)
        seconds = time.perf_counter() - t0
        judged = ctx.trials >= rep.minimum_trials
        write_json(stage.folder / "metrics.json", {
            "reproduction": name, "title": rep.title, "source": rep.source,
            "trials": ctx.trials, "seed": ctx.seed, "plant": plant,
            "judged": judged, "min_trials": rep.minimum_trials,
            "metrics": metrics,
            "claims": [c.to_dict() for c in claims],
            "summary": tally(claims),
            "figures": [p.name for p in ctx.figures], "seconds": round(seconds, 2),
        })
    figures = [out / p.relative_to(stage.folder) for p in ctx.figures]  # where they are now
    return Result(name, metrics, claims, figures, out, seconds, judged)
