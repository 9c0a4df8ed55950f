"""Diedrichsen 2007, Suppl. Fig. S3: the within- and between-hand corrections of Fig. S1 against
the perturbed arm's stiffness (``diedrichsen2007-figS3``, both plants).

Parameters: :data:`STIFFNESS_SWEEP`, 0–3200 N/m around the paper's fit (129.9 N/m). Sweep the
noise-free corrections (:func:`mjofc.tasks.reproductions.diedrichsen2007.euclidean.sweep_point`,
:func:`mjofc.tasks.reproductions.diedrichsen2007.pair.sweep_point`) → the metrics and rank
trends of :func:`~.metrics.s3_metrics` → plot (:mod:`.figures`) → the claims of
:func:`~.metrics.figS3_claims`.
"""

from __future__ import annotations

from ...outputs.executor import run_map
from .. import reproduction
from .euclidean import sweep_point as euclidean_point
from .figures import figS3_figure, figS3_mujoco_figure
from .metrics import CURSORS, PLANTS, figS3_claims, s3_metrics
from .pair import sweep_point as pair_point

__all__ = ["STIFFNESS_SWEEP", "sweep", "fig_s3"]

STIFFNESS_SWEEP = (0.0, 10.0, 25.0, 50.0, 100.0, 129.9, 200.0, 400.0, 800.0, 1600.0, 3200.0)  # N/m


def sweep(point, ks, *, processes=None, label: str = "figS3") -> dict:
    """{cursor: [point((cursor, k)) for k in ks]}: a stiffness sweep of ``point`` (a picklable
    function returning {"within", "between", "peak_ratio"}), in parallel (:func:`run_map`)."""
    jobs = [(c, k) for c in CURSORS for k in ks]
    out = iter(run_map(point, jobs, label=label, processes=processes))
    return {c: [next(out) for _ in ks] for c in CURSORS}


@reproduction("diedrichsen2007-figS3", title="Correction rates against arm stiffness (Fig. S3)",
              source="Diedrichsen 2007, Suppl. 'Sensitivity Analysis of Arm Stiffness', Fig. S3", trials=1,
              plants=PLANTS)
def fig_s3(ctx):
    """Within- and between-hand correction (as in Fig. S1) over stiffness 0–3200 N/m
    (deterministic; ``trials`` unused). ``*_vs_stiffness`` are the one-cursor values.

    The supplement's "correction rate" is read as these displacement shares (its text: "more of
    the correction is performed by the mechanical resistance of the arm against perturbations";
    :mod:`.metrics`). The trend claims hold at every step of the sweep, with Spearman p < 0.01;
    the sharing with one cursor, at every stiffness (:func:`~.metrics.figS3_claims`).

    ``--plant mujoco``: the same measures on the MuJoCo pair over the same stiffness values,
    the perturbed arm's lateral spring toward its planned path, from noise-free closed loops
    (:func:`mjofc.tasks.experiments.bimanual_runs.field_response`); the Euclidean sweep is run
    too, for ``figS3_mujoco.png``, which puts the Euclidean and the MuJoCo curves side by side.

    Divergence: the spring is an explicit force on MuJoCo's 10-ms Euler step, so a stiff enough
    one makes the loop unstable — on the pair between 30,000 and 33,000 N/m (one cursor;
    between 33,000 and 36,000 with two), on the Euclidean model at 25,000 N/m. Every value of
    the sweep (at most 3,200 N/m) is an order of magnitude below that and runs. A value that
    diverged is not dropped or clipped: ``bimanual_runs`` raises a ``ValueError`` naming the
    stiffness (the MuJoCo sweep runs first, so with ``--plant mujoco`` it is the pair's
    message), the reproduction stops, and no ``metrics.json`` is written — the trend claims
    need every point of the sweep.
    """
    ks = list(STIFFNESS_SWEEP)
    processes = 1 if ctx.quick else None
    if ctx.plant == "mujoco":
        metrics = s3_metrics(ks, sweep(pair_point, ks, processes=processes, label="figS3 (MuJoCo)"))
        euclid = s3_metrics(ks, sweep(euclidean_point, ks, processes=processes, label="figS3"))
        figS3_mujoco_figure(ctx, metrics, euclid)
    else:
        metrics = s3_metrics(ks, sweep(euclidean_point, ks, processes=processes, label="figS3"))
        figS3_figure(ctx, metrics)
    return metrics, figS3_claims(metrics)
