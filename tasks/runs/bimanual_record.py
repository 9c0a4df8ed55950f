"""Diedrichsen 2007's experiment on the MuJoCo pair as one recorded run: noise-free
corrections, noisy trials, a video of both arms and a rerun recording (:func:`run_and_record`).

The experiment is :mod:`mjofc.tasks.experiments.bimanual` (builder, field, spring) and
:mod:`mjofc.tasks.experiments.bimanual_runs` (runs, corrections); the writers
are :mod:`mjofc.tasks.outputs.render`, :mod:`mjofc.tasks.outputs.rerun_log` and
:mod:`mjofc.tasks.outputs.results`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...models.diedrichsen import field_gain_for
from ..experiments.bimanual import (CURSORS, DIRECTIONS, FIELD_GAIN, OTHER_SITE, PERTURBED_SITE, STIFFNESS, build,
                                    check_parameters)
from ..experiments.bimanual_runs import correction_measures, field_response, noisy_trials
from ..sim.perturbations import lateral_field

__all__ = ["run_and_record"]


def run_and_record(video, rerun, *, cursor: str = "one", direction: str = "rightward",
                   field_gain: float = FIELD_GAIN, stiffness: float = STIFFNESS, trials: int = 20,
                   seed: int = 0, ghosts: int = 3, max_logged_trials: int = 20, summary=None) -> dict:
    """Run the experiment on the MuJoCo pair and write a video of both arms and a rerun recording.

    ``cursor`` "one"/"two"; ``direction`` "leftward"/"rightward" (the field on the left hand,
    F_x = ±field_gain · v_y; ``field_gain`` >= 0, N·s/m, 0 for no field); ``stiffness`` (N/m) the perturbed arm's lateral spring;
    ``trials`` noisy trials (sensory noise, ``seed``); ``video`` (``.mp4``/``.gif``, trial 0
    and ``ghosts`` faint trials, field force arrows, the targets) and ``rerun`` (``.rrd``,
    :func:`mjofc.tasks.outputs.rerun_log.log_trials`): paths, or None to skip one; ``summary``: an
    optional ``.json`` path for the returned dict. Everything is simulated and checked before
    the first file is written; each file is written atomically and, if a later one fails, the
    earlier ones are removed. Returns the noise-free corrections (``within_correction``,
    ``between_correction``, ``peak_ratio``), the mean hand end points, the targets and the
    paths written.

    Raises ``ValueError`` for a bad argument or when the closed loop diverges (naming the
    stiffness or the field gain).
    """
    from ..outputs.render import SUFFIXES

    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be 'leftward' or 'rightward'; got {direction!r}")
    if cursor not in CURSORS:
        raise ValueError(f"cursor must be 'one' or 'two'; got {cursor!r}")
    b, k = check_parameters(field_gain, stiffness)
    if b < 0:
        raise ValueError(f"field_gain (N·s/m) must be >= 0, the field's |b| (direction gives its sign); got {field_gain!r}")
    gain = field_gain_for(direction, b)
    for name, v, lo in (("trials", trials, 1), ("ghosts", ghosts, 0), ("max_logged_trials", max_logged_trials, 1),
                        ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"{name} must be an integer >= {lo}; got {v!r}")
    if video is None and rerun is None:
        raise ValueError("give a video path, a rerun path or both")
    if video is not None and Path(video).suffix.lower() not in SUFFIXES:
        raise ValueError(f"video {str(video)!r} must end in one of {', '.join(SUFFIXES)}")
    if rerun is not None and Path(rerun).suffix.lower() != ".rrd":
        raise ValueError(f"rerun recording {str(rerun)!r} must end in .rrd")
    if summary is not None and Path(summary).suffix.lower() != ".json":
        raise ValueError(f"summary {str(summary)!r} must end in .json")

    exp = build(cursor)
    out = {"cursor": cursor, "direction": direction, "field_gain_n_s_per_m": gain,
           "stiffness_n_per_m": k, "trials": int(trials), "seed": int(seed)}
    if gain != 0:
        c = correction_measures(field_response(exp, gain, k))
        out.update(within_correction=c.within, between_correction=c.between, peak_ratio=c.peak_ratio)
    res = noisy_trials(exp, gain, k, int(trials), np.random.default_rng(seed),
                       meta={"experiment": "diedrichsen2007-bimanual", "cursor": cursor, "direction": direction})
    sites = [PERTURBED_SITE, OTHER_SITE]
    hand_pos = np.stack([res.hand[s] for s in sites], axis=2)               # (T, N, 2, 3)
    M = np.zeros((3, 3))
    M[:2, :2] = lateral_field(abs(gain), 1 if gain >= 0 else -1) if gain != 0 else 0.0
    forces = np.zeros_like(hand_pos)
    forces[:, :, 0] = res.hand_vel[PERTURBED_SITE] @ M.T                     # the field (not the spring)
    T, N = hand_pos.shape[:2]
    targets = np.broadcast_to(exp.world_targets(), (T, N) + exp.world_targets().shape)
    for s in sites:
        out[f"{s}_end_mean_m"] = res.hand[s][:, -1].mean(axis=0).tolist()
    out["goal_m"] = {s: g.tolist() for s, g in exp.goal.items()}

    written = []
    try:
        if video is not None:
            from ..outputs.render import render_trials
            render_trials(exp.model, res.qpos, video, t=res.t, targets=targets, forces=forces,
                          ghosts=min(int(ghosts), T - 1), hand_sites=sites,
                          markers=hand_pos.mean(axis=2) if cursor == "one" else None,
                          marker_label="cursor (mean of the hands)",
                          force_label=f"field on the {PERTURBED_SITE.replace('_', ' ')}",
                          caption=f"Diedrichsen 2007 pair: {cursor} cursor, {direction} field {abs(gain):g} N·s/m")
            written.append(Path(video))
        if rerun is not None:
            from ..outputs.rerun_log import log_trials
            log_trials(rerun, t=res.t, hand_pos=hand_pos, targets=targets, x=res.x, xhat=res.xhat, u=res.u,
                       muscle_force=res.act, perturbation=forces, gains=np.asarray(exp.policy.L), hand_names=sites,
                       hand_vel=np.stack([res.hand_vel[s] for s in sites], axis=2),
                       state_names=list(exp.lqg.state_labels), max_trials=min(int(max_logged_trials), T),
                       app_id=f"mjofc-diedrichsen2007-{cursor}-cursor",
                       control_names=[exp.model.actuator(i).name for i in range(exp.model.nu)])
            written.append(Path(rerun))
        out["files"] = {"video": None if video is None else str(video), "rerun": None if rerun is None else str(rerun),
                        "summary": None if summary is None else str(summary)}
        if summary is not None:
            from ..outputs.results import write_json
            write_json(summary, out)
    except BaseException:
        for p in written:
            p.unlink(missing_ok=True)
        raise
    return out
