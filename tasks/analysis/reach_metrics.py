"""Trajectory and perturbation measures of a point-to-point reach, per hand site: pure functions
of arrays (trials, time, 3), as everywhere in mjofc.

The **lateral** position of the hand is its signed distance from the straight line from the
trial's start point to its target, in the horizontal (x, y) plane, positive to the right of the
direction of motion seen from above (+z up, MuJoCo's convention): a reach along +y has +x on its
right. The perturbation measures of force-field and pulse experiments (e.g. the curl field of
Shadmehr & Mussa-Ivaldi 1994, the mechanical pulses of Nashed, Crevecoeur & Scott 2012) are
taken on the mean lateral position over trials:

* ``lateral_peak_m``: the mean lateral position at the time its magnitude is largest (signed);
* ``lateral_end_m``: the mean lateral position at the end of the trial.

The end-point scatter is described by its covariance: standard deviations along and across the
start–target line, and the principal axes of the horizontal covariance (the end-point ellipse).
Every mean over trials comes with its standard error (s.d. / √trials, ``*_se``); with one trial
a standard error (and a standard deviation) is undefined and is ``None``, never 0.
"""

from __future__ import annotations

import numpy as np

__all__ = ["mean_se", "lateral_frame", "lateral_position", "end_covariance_axes", "reach_metrics"]

# the lateral direction needs a movement with a horizontal component: below this share of the
# start–target distance in the (x, y) plane (a vertical movement), "right of the motion" is undefined
MIN_HORIZONTAL_SHARE = 0.1


def mean_se(values) -> tuple[float, float | None]:
    """Mean over the first axis of ``values`` (trials, ...) and its standard error s.d./√n
    (ddof 1; None with one trial). Scalars per trial give floats; otherwise arrays."""
    v = np.asarray(values, float)
    n = v.shape[0]
    if n == 0:
        raise ValueError("mean_se needs at least one trial")
    mean = v.mean(axis=0)
    se = v.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else None
    if v.ndim == 1:
        return float(mean), (None if se is None else float(se))
    return mean, se


def lateral_frame(start, target) -> tuple[np.ndarray, np.ndarray] | None:
    """Unit vectors (direction of motion, right of it) per trial, each (trials, 3), of the
    horizontal lines from ``start`` to ``target`` (trials, 3) (or (3,)); None when some trial has
    no horizontal movement (less than :data:`MIN_HORIZONTAL_SHARE` of its distance, or none)."""
    start, target = np.atleast_2d(np.asarray(start, float)), np.atleast_2d(np.asarray(target, float))
    d = np.broadcast_to(target - start, np.broadcast_shapes(start.shape, target.shape)).copy()
    d[:, 2] = 0.0
    horizontal = np.linalg.norm(d, axis=1)
    total = np.linalg.norm(target - start, axis=1) * np.ones(len(d))
    if not np.all((horizontal > 0) & (horizontal >= MIN_HORIZONTAL_SHARE * total)):
        return None
    d /= horizontal[:, None]
    right = np.stack([d[:, 1], -d[:, 0], np.zeros(len(d))], axis=1)  # d × z: clockwise seen from above
    return d, right


def lateral_position(path, target) -> np.ndarray | None:
    """Signed lateral position (trials, time) in m of ``path`` (trials, time, 3) relative to each
    trial's line from its first point to ``target`` (trials, 3) or (3,), positive to the right
    of the motion; None when the movement has no horizontal direction (:func:`lateral_frame`)."""
    path = np.asarray(path, float)
    frame = lateral_frame(path[:, 0], target)
    if frame is None:
        return None
    _, right = frame
    return np.einsum("tnd,td->tn", path - path[:, :1], np.broadcast_to(right, (path.shape[0], 3)))


def end_covariance_axes(points) -> tuple[np.ndarray, np.ndarray]:
    """Principal axes of the horizontal scatter of ``points`` (trials, 3): the standard deviations
    along them (major first, m) and the unit axes (2, 2) as rows, from the (x, y) covariance
    (ddof 1; needs two trials or more)."""
    xy = np.asarray(points, float)[:, :2]
    if xy.shape[0] < 2:
        raise ValueError("a covariance needs at least two trials")
    w, v = np.linalg.eigh(np.cov(xy, rowvar=False))
    order = np.argsort(w)[::-1]
    return np.sqrt(np.clip(w[order], 0.0, None)), v[:, order].T


def reach_metrics(site: str, t, path, vel, target) -> dict:
    """The measures of one hand ``site``: ``path`` and ``vel`` (trials, time, 3) in m and m/s at
    the times ``t`` (time,) s, ``target`` (trials, 3) or (3,) where each trial should end (m).

    Keys (each prefixed ``<site>_``; ``*_se`` the standard error of a mean over trials):
    ``end_error_mean_path_m`` (distance of the mean end point from the mean target; its ``_se``
    by the delta method, the s.e. of the mean end point along the error's direction),
    ``end_error_per_trial_m`` (mean distance per trial), ``end_sd_m`` (s.d. of x, y, z),
    ``end_sd_along_m`` / ``end_sd_across_m`` (s.d. along / across the start–target line),
    ``end_cov_axes_m`` (s.d. along the principal axes of the horizontal end-point covariance,
    major first), ``end_cov_major_angle_deg`` (the major axis' angle from the direction of motion,
    counter-clockwise seen from above, in [-90, 90)), ``lateral_peak_m`` (with ``_se`` and
    ``lateral_peak_time_s``), ``lateral_end_m``, ``peak_speed_m_s`` (peak of the mean velocity's
    speed, with ``peak_speed_time_s``) and ``peak_speed_per_trial_m_s`` (mean of each trial's
    peak speed). Measures that need two trials (s.d., covariance) or a horizontal movement
    (lateral, along/across) are None where undefined.
    """
    t, path, vel = np.asarray(t, float), np.asarray(path, float), np.asarray(vel, float)
    if path.ndim != 3 or path.shape[2] != 3 or vel.shape != path.shape or t.shape != path.shape[1:2]:
        raise ValueError(f"path and vel must be (trials, time, 3) with t (time,); got {path.shape}, "
                         f"{vel.shape}, {t.shape}")
    trials = path.shape[0]
    target = np.broadcast_to(np.asarray(target, float), (trials, 3))
    end = path[:, -1]
    m = {}
    err = end.mean(0) - target.mean(0)
    dist = float(np.linalg.norm(err))
    m[f"{site}_end_error_mean_path_m"] = dist
    m[f"{site}_end_error_mean_path_m_se"] = _along_se(end, err / dist if dist > 0 else None)
    per_trial, per_trial_se = mean_se(np.linalg.norm(end - target, axis=1))
    m[f"{site}_end_error_per_trial_m"], m[f"{site}_end_error_per_trial_m_se"] = per_trial, per_trial_se
    m[f"{site}_end_sd_m"] = [float(v) for v in end.std(axis=0, ddof=1)] if trials > 1 else None

    frame = lateral_frame(path[:, 0], target)
    along = across = angle = None
    if frame is not None and trials > 1:
        d, right = frame
        rel = end - path[:, 0]
        along = float(np.einsum("td,td->t", rel, d).std(ddof=1))
        across = float(np.einsum("td,td->t", rel, right).std(ddof=1))
    axes = None
    if trials > 1:
        sd, vec = end_covariance_axes(end)
        axes = [float(v) for v in sd]
        if frame is not None:
            d_mean = frame[0].mean(0)
            heading = np.arctan2(d_mean[1], d_mean[0])
            a = np.degrees(np.arctan2(vec[0, 1], vec[0, 0]) - heading)
            angle = float((a + 90.0) % 180.0 - 90.0)  # an axis, not a direction: modulo 180°
    m[f"{site}_end_sd_along_m"], m[f"{site}_end_sd_across_m"] = along, across
    m[f"{site}_end_cov_axes_m"], m[f"{site}_end_cov_major_angle_deg"] = axes, angle

    lateral = lateral_position(path, target)
    peak = peak_se = peak_t = end_lat = end_lat_se = None
    if lateral is not None:
        mean, se = mean_se(lateral)
        k = int(np.argmax(np.abs(mean)))
        peak, peak_t, end_lat = float(mean[k]), float(t[k]), float(mean[-1])
        peak_se = None if se is None else float(se[k])
        end_lat_se = None if se is None else float(se[-1])
    m[f"{site}_lateral_peak_m"], m[f"{site}_lateral_peak_m_se"] = peak, peak_se
    m[f"{site}_lateral_peak_time_s"] = peak_t
    m[f"{site}_lateral_end_m"], m[f"{site}_lateral_end_m_se"] = end_lat, end_lat_se

    speed_mean = np.linalg.norm(vel.mean(0), axis=1)
    k = int(np.argmax(speed_mean))
    m[f"{site}_peak_speed_m_s"], m[f"{site}_peak_speed_time_s"] = float(speed_mean[k]), float(t[k])
    peaks, peaks_se = mean_se(np.linalg.norm(vel, axis=2).max(axis=1))
    m[f"{site}_peak_speed_per_trial_m_s"], m[f"{site}_peak_speed_per_trial_m_s_se"] = peaks, peaks_se
    return m


def _along_se(points, u) -> float | None:
    """Standard error of the mean of ``points`` (trials, 3) along the unit vector ``u`` (the
    delta-method s.e. of the mean's distance from a fixed point in that direction); None with one
    trial or no direction."""
    if u is None or points.shape[0] < 2:
        return None
    return float((points @ u).std(ddof=1) / np.sqrt(points.shape[0]))
