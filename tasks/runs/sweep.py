"""Parameter sweeps of a registered task: the task run at every point of a grid of options, one
row of metrics per point (``mjofc sweep`` and :func:`sweep`).

    sweep("arm_reach", {"field_gain": [0, 5, 10, 15]}, trials=50, seed=0, options={"field": "curl"})

The grid is the full product of the swept options' values (the first option varies slowest).
Each grid point runs :func:`mjofc.tasks.runs.task_run.run_task` with its own seed, drawn from
``numpy.random.SeedSequence(seed).spawn``: the numbers of a point depend only on the sweep's
seed and the point's place in the grid, never on how the work is split (serially, on local
processes or on a Dask cluster, :func:`mjofc.tasks.outputs.executor.run_map`), and a row is
reproduced alone by ``mjofc run TASK --seed <its seed>`` with its options.

A sweep written to a folder holds ``sweep.csv`` (one row per grid point: the option values, the
seed, then every scalar metric and its standard error), ``sweep.png`` (each headline metric
against the first swept option, one line per value of the others, error bars ±1 s.e.) and
``sweep.json`` (the sweep's arguments); the folder is written whole or not at all.
"""

from __future__ import annotations

import ast
import inspect
import itertools
import numbers
from pathlib import Path

import numpy as np

from ..outputs.executor import run_map
from ..outputs.results import StagedFolder, atomic_write, check_output_folder, save_figure, write_json

__all__ = ["sweep", "parse_values", "point_seeds", "write_sweep", "OUTPUTS", "HEADLINE"]

OUTPUTS = ("sweep.csv", "sweep.png", "sweep.json")
# the metrics drawn in sweep.png: these per hand site, and the realized cost
HEADLINE = ("_lateral_peak_m", "_lateral_end_m", "_end_error_mean_path_m", "_peak_speed_m_s")
_NOT_METRICS = ("task", "options", "seed", "files")


def parse_values(text: str) -> list:
    """The values of a swept option: comma-separated numbers (``0,5,10``) or a Python literal
    list (``[(0.01, 0.01), (0.01, 0.2)]``), read with ``ast.literal_eval`` (never eval); a bare
    word stands for a string (``curl,left``)."""
    text = text.strip()
    if text.startswith("["):
        try:
            values = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            raise ValueError(f"cannot read the list {text!r}: give Python literals, e.g. "
                             "[(0.01, 0.01), (0.01, 0.2)]") from None
        if not isinstance(values, list):
            raise ValueError(f"values must be a list [...]; got {text!r}")
    elif text.startswith("("):
        raise ValueError(f"give tuple values as a list, e.g. [{text}]; got {text!r}")
    else:
        values = []
        for piece in text.split(","):
            piece = piece.strip()
            try:
                values.append(ast.literal_eval(piece))
            except (ValueError, SyntaxError):
                if not piece.isidentifier():
                    raise ValueError(f"cannot read the value {piece!r} of {text!r}: give numbers, words or a "
                                     "Python literal list") from None
                values.append(piece)
    if not values:
        raise ValueError(f"no values given in {text!r}")
    return values


def point_seeds(seed: int, n: int) -> list[int]:
    """The seeds of ``n`` grid points: one ``SeedSequence(seed).spawn`` child each, as an integer
    that ``mjofc run --seed`` accepts."""
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(n)]


def _check(task: str, grid, options: dict, trials, seed) -> dict:
    from ..envs.registry import get

    entry = get(task)  # an unknown task: one clear line before anything runs
    if isinstance(grid, dict):
        grid = dict(grid)
    else:
        try:
            grid = dict(grid)
        except (TypeError, ValueError):
            raise ValueError(f"grid must map option names to lists of values; got {grid!r}") from None
    if not grid:
        raise ValueError("grid must name at least one option to sweep")
    params = inspect.signature(entry.factory).parameters
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    for name, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, (list, tuple, np.ndarray)) or len(values) == 0:
            raise ValueError(f"grid option {name!r} must have a non-empty list of values; got {values!r}")
        if name in options:
            raise ValueError(f"option {name!r} is both swept (grid) and fixed (options); give it once")
    for name in list(grid) + list(options):
        if name == "seed":
            raise ValueError("the trials' seed is the sweep's seed=...; it is not an option to sweep or fix")
        if not open_ended and name not in params:
            raise ValueError(f"task {task!r} has no option {name!r}; its options: {', '.join(params)}")
    if isinstance(trials, bool) or not isinstance(trials, numbers.Integral) or trials < 1:
        raise ValueError(f"trials must be an integer >= 1; got {trials!r}")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0; got {seed!r}")
    return {k: list(v) for k, v in grid.items()}


def _grid_point(job) -> dict:
    """Run one grid point; its scalar metrics, numbers and words such as ``invalid_reason`` (a
    worker's function: module level, picklable)."""
    from .task_run import run_task

    task, options, trials, seed = job
    metrics = run_task(task, None, trials=trials, seed=seed, options=options).metrics
    return {k: v for k, v in metrics.items()
            if k not in _NOT_METRICS and (v is None or isinstance(v, (bool, numbers.Real, str)))}


def sweep(task: str, grid, *, trials: int = 100, seed: int = 0, options: dict | None = None,
          processes: int | None = None, executor=None, scheduler: str | None = None, out=None):
    """Run ``task`` at every point of ``grid`` ({option: [values]}) with the fixed ``options``,
    ``trials`` trials per point; returns a pandas DataFrame, one row per point: the swept and
    fixed option values, ``seed`` (the point's own), then every scalar metric of
    :func:`~mjofc.tasks.runs.task_run.summarize` and its standard error (``*_se``).

    ``processes``, ``executor``, ``scheduler``: where the points run
    (:func:`~mjofc.tasks.outputs.executor.run_map`; the numbers are the same everywhere).
    ``out``: a folder to write sweep.csv, sweep.png and sweep.json to (checked before anything
    runs; replaced whole).
    """
    import pandas as pd

    options = dict(options or {})
    grid = _check(task, grid, options, trials, seed)
    if out is not None:
        check_output_folder(out, OUTPUTS)
    names = list(grid)
    points = [dict(zip(names, combo)) for combo in itertools.product(*grid.values())]
    seeds = point_seeds(seed, len(points))
    jobs = [(task, {**options, **p}, int(trials), s) for p, s in zip(points, seeds)]
    results = run_map(_grid_point, jobs, processes=processes, executor=executor, scheduler=scheduler,
                      label=f"sweep {task}")
    rows = [{**p, **options, "seed": s, **m} for p, s, m in zip(points, seeds, results)]
    columns = list(dict.fromkeys(k for r in rows for k in r))
    df = pd.DataFrame([[r.get(c) for c in columns] for r in rows], columns=columns)
    df.attrs.update(task=task, grid=grid, options=options, trials=int(trials), seed=int(seed))
    if out is not None:
        write_sweep(out, df)
    return df


def write_sweep(out, df) -> Path:
    """Write ``df`` (a :func:`sweep`'s DataFrame, its arguments in ``df.attrs``) to the folder
    ``out``: sweep.csv, sweep.png and sweep.json, as a whole."""
    attrs = df.attrs
    with StagedFolder(out, OUTPUTS) as stage:
        atomic_write(stage.path(Path(out) / "sweep.csv"), lambda tmp: df.to_csv(tmp, index=False))
        fig = sweep_figure(df, list(attrs["grid"]), f"{attrs['task']}: {attrs['trials']} trials per point, "
                                                    f"seed {attrs['seed']}")
        save_figure(fig, stage.path(Path(out) / "sweep.png"))
        write_json(stage.path(Path(out) / "sweep.json"),
                   {"task": attrs["task"], "grid": attrs["grid"], "options": attrs["options"],
                    "trials": attrs["trials"], "seed": attrs["seed"], "point_seeds": df["seed"].tolist(),
                    "columns": list(df.columns)})
    return Path(out)


def _number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def sweep_figure(df, swept: list[str], title: str):
    """Each headline metric against the first swept option (a numeric axis for numbers, one tick
    per value otherwise), one line per combination of the other swept options, ±1 s.e. bars."""
    import matplotlib.pyplot as plt

    x_name, others = swept[0], swept[1:]
    metrics = [c for c in df.columns if c.endswith(HEADLINE) and df[c].notna().any()]
    metrics += [c for c in ("mean_cost",) if c in df.columns]
    metrics = metrics[:8] or [c for c in df.columns if c not in swept][:1]
    xs = list(dict.fromkeys(map(repr, df[x_name])))
    numeric = all(_number(v) for v in df[x_name])
    cols = min(len(metrics), 4)
    rows = (len(metrics) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.1 * rows), squeeze=False)
    keys = [tuple(repr(v) for v in row) for row in df[others].itertuples(index=False)] if others else [()] * len(df)
    groups = {k: df[[key == k for key in keys]] for k in dict.fromkeys(keys)}  # values may be lists: by repr
    for ax, metric in zip(axes.flat, metrics):
        for key, sub in groups.items():
            x = sub[x_name].astype(float) if numeric else [xs.index(repr(v)) for v in sub[x_name]]
            y = sub[metric].astype(float)
            se = sub[f"{metric}_se"].astype(float) if f"{metric}_se" in sub else None
            label = ", ".join(f"{n}={v}" for n, v in zip(others, key)) or None
            ax.errorbar(x, y, yerr=se, marker="o", ms=4, capsize=3, label=label)
        if not numeric:
            ax.set_xticks(range(len(xs)), xs, rotation=20, fontsize=7)
        ax.set_xlabel(x_name), ax.set_title(metric, fontsize=9)
        if others:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(metrics):]:
        ax.set_visible(False)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
