"""Diedrichsen 2007 on the MuJoCo pair in one run: the gains and Fig. S1 on the pair, their
claims, and the comparison with the Euclidean model (``diedrichsen2007-mujoco``).

The pair's runs are :mod:`.pair` (the experiment: :mod:`mjofc.tasks.experiments.bimanual`,
:mod:`mjofc.tasks.experiments.bimanual_runs`); the Euclidean model's numbers come from
:mod:`.euclidean`; nothing of either is re-implemented here.
"""

from __future__ import annotations

import numpy as np

from .. import paper, reproduction
from .euclidean import corrections
from .fig_s1 import fig_s1
from .gains import gains
from .metrics import CURSORS
from .pair import L_SITE, R_SITE, experiment

__all__ = ["mujoco"]


@reproduction("diedrichsen2007-mujoco", title="Bimanual feedback on the MuJoCo pair: gains and Fig. S1",
              source="Diedrichsen 2007, Suppl. S1–S10 and Fig. S1, on the MJCF pair", trials=200,
              plants=("mujoco",))
def mujoco(ctx):
    """``diedrichsen2007-gains`` and ``diedrichsen2007-figS1`` on the pair in one run (their
    metrics, figures and claims), plus the comparison with the Euclidean model.

    offdiag_gain_ratio: Frobenius norm of L's between-arm blocks (each arm's commands on the
    other arm's joint, muscle and sensory-filter states) over that of the within-arm blocks,
    all time steps (:func:`mjofc.tasks.experiments.bimanual.offdiag_gain_ratio`). within / between
    correction: :func:`mjofc.tasks.experiments.diedrichsen.correction_measures` on the pair's
    hands, noise-free, means over the leftward and rightward fields; positive reduces the task
    error. Added here: ``euclidean_*`` (the Euclidean model's corrections), the planned reach's
    end (the one-cursor hands splay outward), ``between_correction_mujoco_over_euclidean_one_cursor``
    and the claim that the pair's between-hand correction has the Euclidean one's sign and order
    of magnitude (the supplement: "very similar results can be obtained with a nonlinear,
    joint-based model"; the sharing "is stable across a wide range of parameters and model
    specifications").
    """
    gm, gc = gains(ctx)
    sm, sc = fig_s1(ctx)
    metrics = {**gm, **sm}
    exps = {c: experiment(c) for c in CURSORS}
    for c in CURSORS:
        ec = corrections(c)
        metrics[f"euclidean_within_correction_{c}_cursor"] = ec["within"]
        metrics[f"euclidean_between_correction_{c}_cursor"] = ec["between"]
        plan, start = exps[c].plan, exps[c].start
        metrics[f"planned_end_outward_offset_{c}_cursor_m"] = float(
            np.mean([-(plan[L_SITE][-1, 0] - start[L_SITE][0]), plan[R_SITE][-1, 0] - start[R_SITE][0]]))
        metrics[f"planned_end_forward_{c}_cursor_m"] = float(
            np.mean([plan[s][-1, 1] - start[s][1] for s in (L_SITE, R_SITE)]))
    metrics["spring_anchor"] = "path"
    metrics["state_dimension"] = exps["one"].lqg.n

    ratio = metrics["between_correction_one_cursor"] / metrics["euclidean_between_correction_one_cursor"]
    metrics["between_correction_mujoco_over_euclidean_one_cursor"] = ratio
    decades = float(np.log10(ratio)) if ratio > 0 else float("nan")
    claims = gc + sc + [
        paper("one cursor: the MuJoCo pair (a nonlinear, joint-based model) shares the correction with the Euclidean "
              "model's sign and order of magnitude",
              ratio > 0 and abs(decades) < 0.5,
              f"between-hand correction: MuJoCo {metrics['between_correction_one_cursor']:.4f}, Euclidean "
              f"{metrics['euclidean_between_correction_one_cursor']:.4f} (ratio {ratio:.2f}, "
              f"log10 {decades:+.2f}; noise-free, means over the field directions)",
              quote="very similar results can be obtained with a nonlinear, joint-based model … shared corrections "
                    "in the one-cursor condition (in the correct order of magnitude) is stable across a wide range "
                    "of parameters and model specifications",
              where="Suppl., System Model; Sensitivity Analysis of Arm Stiffness",
              criterion="the same sign and order of magnitude: ratio > 0 and |log10(MuJoCo / Euclidean)| < 0.5 (the "
                        "ratio rounds to 10⁰)"),
    ]
    return metrics, claims
