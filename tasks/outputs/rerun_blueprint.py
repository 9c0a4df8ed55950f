"""The layout a trial recording opens with in the Rerun viewer (a ``rerun.blueprint``), and
reading it back from the file.

:func:`trials_blueprint` lays out what :func:`mjofc.tasks.outputs.rerun_log.log_trials` wrote:
on the left a 3-D view from above of the hands, their paths, the targets and the force arrows
(every logged trial and the mean); on the right, time series of the hand speed and the lateral
deviation (every logged trial, the mean bold), the commands of trial 0 and, one tab per group of
states, trial 0's true state against the estimator's estimate. Rerun's view contents select
whole subtrees (``path/**``) or single paths, so the panels name the logged trials' paths.

The blueprint is saved in the ``.rrd`` itself, as its own store beside the recording
(``RecordingStream.save(path, default_blueprint=...)``): ``rerun FILE`` opens with it, and
:func:`read_blueprint` finds its views with rerun's own reader (``rerun.chunk.RrdReader``).
"""

from __future__ import annotations

import os
from typing import Mapping, Sequence

import numpy as np

__all__ = ["trials_blueprint", "read_blueprint"]


def trials_blueprint(*, trials: int, hands: Sequence[str], center, span: float, lateral: bool,
                     controls: Sequence[str], state_groups: Mapping[str, Sequence[str]], title: str | None = None):
    """The ``rerun.blueprint.Blueprint`` of a recording of ``trials`` logged trials.

    ``hands``: the hand names (entity parts); ``center`` (3,), ``span`` (m): where the hands
    move, for the top view's eye; ``lateral``: whether lateral deviations were logged;
    ``controls``: the command names (``u``); ``state_groups``: {panel name: state names} for the
    true-versus-estimated panels (trial 0); ``title``: the 3-D view's name.
    """
    import rerun.blueprint as rrb

    center = np.asarray(center, float)
    height = max(3.0 * float(span), 0.3)
    top = rrb.Spatial3DView(
        name=title or "hands, targets and forces (top view)", origin="/", contents=["+ trials/**", "+ mean/**"],
        eye_controls=rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=center + [0.0, 0.0, height],
                                       look_target=center, eye_up=[0.0, 1.0, 0.0]))
    per_trial = range(trials)
    series = [rrb.TimeSeriesView(name="hand speed (m/s), every trial, mean bold",
                                 contents=[f"trials/{k}/speed/**" for k in per_trial] + ["mean/speed/**"],
                                 plot_legend=rrb.PlotLegend(visible=False))]
    if lateral:
        series.append(rrb.TimeSeriesView(name="lateral deviation (m, + right of the start-target line)",
                                         contents=[f"trials/{k}/lateral/**" for k in per_trial] + ["mean/lateral/**"],
                                         plot_legend=rrb.PlotLegend(visible=False)))
    if controls:
        series.append(rrb.TimeSeriesView(name="commands u (trial 0)", contents=["trials/0/u/**"]))
    states = [rrb.TimeSeriesView(name=f"{group}: true (thick) vs estimated (trial 0)",
                                 contents=[f"trials/0/{kind}/{n}" for n in names for kind in ("x", "xhat")])
              for group, names in state_groups.items() if names]
    if states:
        series.append(rrb.Tabs(*states, name="true vs estimated states"))
    right = rrb.Vertical(*series, row_shares=[1.0] * len(series))
    return rrb.Blueprint(rrb.Horizontal(top, right, column_shares=[2.0, 3.0]), collapse_panels=False)


def read_blueprint(path) -> dict | None:
    """The blueprint saved in the recording ``path``: ``{"application_id": ..., "views":
    {view name: {"kind": view class, "contents": [query expressions]}}}``; None without one."""
    from rerun.chunk import RrdReader

    reader = RrdReader(os.fspath(path))
    stores = reader.blueprints()
    if not stores:
        return None
    names, kinds, queries = {}, {}, {}
    for chunk in reader.stream(store=stores[0]):
        entity = chunk.entity_path.lstrip("/")
        if not entity.startswith("view/"):
            continue
        view = entity.split("/")[1]
        batch = chunk.to_record_batch()
        for i, field in enumerate(batch.schema):
            values = [v for v in batch.column(i).to_pylist() if v]
            if not values:
                continue
            if field.name.endswith("display_name"):
                names[view] = values[-1][0] if isinstance(values[-1], list) else values[-1]
            elif field.name.endswith("class_identifier"):
                kinds[view] = values[-1][0] if isinstance(values[-1], list) else values[-1]
            elif field.name.endswith("ViewContents:query"):
                queries[view] = list(values[-1])
    views = {names.get(v, v): {"kind": kinds.get(v), "contents": queries.get(v, [])} for v in set(names) | set(kinds)}
    return {"application_id": stores[0].application_id, "views": views}
