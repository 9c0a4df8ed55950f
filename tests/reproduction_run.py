"""Shared by the reproduction tests: run one reproduction in quick mode and check what it
wrote (metrics.json holds the returned metrics' keys; every figure is a real PNG)."""

import json

from mjofc.tasks import reproductions


def run_checked(name, out, *, trials=None, seed=0, plant="linear", figures_required=True):
    """``reproductions.run(name, out, ..., quick=True)`` plus the checks; returns the result."""
    res = reproductions.run(name, out, trials=trials, seed=seed, plant=plant, quick=True)
    saved = json.loads((out / "metrics.json").read_text())
    assert saved["metrics"].keys() == res.metrics.keys()
    assert (res.figures or not figures_required) and all(p.exists() and p.stat().st_size > 10_000
                                                         for p in res.figures)
    return res
