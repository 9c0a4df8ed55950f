"""Everything above the solvers: closed loop on the MuJoCo plant, experiments, dm-control
environments, outputs, runs and the papers' reproductions.

The sub-packages are layers, in pipeline order; a module imports only from its own layer or
the layers before it (and from :mod:`mjofc.models` and :mod:`mjofc.controllers`), never from a
later one, and no import cycle exists anywhere (``tests/test_layout.py`` checks both)::

    analysis       trajectory measures and submovements: pure functions of arrays
    sim            the closed loop on MuJoCo: the body's and the controller's halves (runtime),
                   the batched loop, perturbations (force fields, pulses, target jumps, gates)
    experiments    experiment builders: reaches on any plant, the bimanual pair, Diedrichsen's
                   model experiments (model + costs + policy, ready to simulate)
    envs           dm-control task environments: the registry and the task factories
    outputs        writers: result folders, videos, rerun recordings, the sweep executor
    runs           a registered task run as a batch into a result folder (``mjofc run``)
    reproductions  the papers, one package per paper

Where a new piece goes: a perturbation → ``sim/perturbations.py``; a metric → ``analysis/``;
a new task → a factory in ``envs/suite.py`` over a builder in ``experiments/``; an output
format → ``outputs/``; a new experiment of a paper → a module in ``reproductions/<paper>/``.

``mjofc.tasks.load(name, **options)`` builds a registered dm-control environment,
``mjofc.tasks.names()`` lists them and ``mjofc.tasks.sweep(task, grid, ...)`` runs a task over a
grid of options into a pandas DataFrame (imported lazily: dm_control loads only when asked).
"""


def load(name: str, **options):
    from .envs.registry import load as _load
    return _load(name, **options)


def names(tag: str | None = None) -> list[str]:
    from .envs.registry import names as _names
    return _names(tag)


def sweep(task: str, grid, **kwargs):
    """``task`` at every point of ``grid`` ({option: [values]}) as a pandas DataFrame, one row per
    point (:func:`mjofc.tasks.runs.sweep.sweep`: ``trials``, ``seed``, ``options``, ``out``, ...)."""
    from .runs.sweep import sweep as _sweep
    return _sweep(task, grid, **kwargs)
