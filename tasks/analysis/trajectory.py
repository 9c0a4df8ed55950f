"""Trajectory analyses shared by the reproductions: positional variance along the path.

:func:`path_variance` is the within-subject positional variance of Todorov & Jordan 2002
(Methods, Experiments 1 and 3): (1) each trajectory is resampled at 100 points equally spaced
along its own path; (2) the average trajectory is the point-wise mean of the resampled paths;
(3) for each average point the nearest point of each trial is found; (4) the variance is the sum
of the x and y variances of those nearest points, as a function of path length, with 5 % of the
path dropped at each end. :func:`modulation_index` is the index of Suppl. Notes §5.

Batched arrays are (trials, time, ...), as everywhere in mjofc.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PathVariance", "resample_along_path", "path_variance", "modulation_index",
           "nearest_index"]


def resample_along_path(paths: np.ndarray, n_points: int = 100) -> np.ndarray:
    """Resample each path (trials, T, d) at ``n_points`` points equally spaced in arc length.

    Linear interpolation between samples; a trial that does not move (zero length) keeps its
    first point. Returns (trials, n_points, d).
    """
    paths = np.asarray(paths, float)
    if paths.ndim == 2:
        paths = paths[None]
    if paths.ndim != 3 or paths.shape[1] < 2:
        raise ValueError(f"paths must be (trials, T >= 2, d); got shape {paths.shape}")
    if n_points < 2:
        raise ValueError(f"n_points must be >= 2; got {n_points}")
    seg = np.linalg.norm(np.diff(paths, axis=1), axis=2)          # (trials, T-1)
    s = np.concatenate([np.zeros((paths.shape[0], 1)), np.cumsum(seg, axis=1)], axis=1)
    out = np.empty((paths.shape[0], n_points, paths.shape[2]))
    for k in range(paths.shape[0]):
        length = s[k, -1]
        if length <= 0:
            out[k] = paths[k, 0]
            continue
        q = np.linspace(0.0, length, n_points)
        # np.interp needs increasing abscissae: samples where the hand is at rest repeat s,
        # which interp handles (it takes one of the equal points); that is harmless here
        for j in range(paths.shape[2]):
            out[k, :, j] = np.interp(q, s[k], paths[k, :, j])
    return out


def _nearest_on_polyline(point: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Nearest point to ``point`` (d,) on each polyline ``poly`` (trials, M, d): (trials, d)."""
    a, b = poly[:, :-1], poly[:, 1:]
    ab = b - a
    denom = np.einsum("tmd,tmd->tm", ab, ab)
    lam = np.einsum("tmd,tmd->tm", point - a, ab) / np.where(denom > 0, denom, 1.0)
    lam = np.clip(np.where(denom > 0, lam, 0.0), 0.0, 1.0)
    proj = a + lam[..., None] * ab                                  # (trials, M-1, d)
    dist = np.einsum("tmd,tmd->tm", proj - point, proj - point)
    best = np.argmin(dist, axis=1)
    return proj[np.arange(poly.shape[0]), best]


@dataclass(frozen=True, eq=False)
class PathVariance:
    """Variance along the mean path.

    s (n_points,): path length of each mean point as a fraction of the mean path's length;
    var (n_points,): sum of the x and y variances of the trials' nearest points (units of the
    paths squared); mean (n_points, d): the mean path; keep (n_points,) bool: inside the
    analysed part of the path (the trimmed ends excluded). Use ``s[keep]``, ``var[keep]``.
    dev2 (trials, n_points), optional: each trial's squared distance from the mean of the
    nearest points (``var = dev2.sum(0) / (trials - 1)``): the per-trial terms of the variance,
    from which its standard error over trials follows.
    """

    s: np.ndarray
    var: np.ndarray
    mean: np.ndarray
    keep: np.ndarray
    dev2: np.ndarray | None = None

    def at(self, point: np.ndarray) -> int:
        """Index of the kept mean point nearest to ``point`` (d,)."""
        return nearest_index(self.mean, point, self.keep)

    def at_fraction(self, frac: float) -> int:
        """Index of the kept mean point whose path fraction is nearest to ``frac``."""
        d = np.where(self.keep, np.abs(self.s - frac), np.inf)
        return int(np.argmin(d))


def nearest_index(path: np.ndarray, point: np.ndarray, mask: np.ndarray | None = None) -> int:
    """Index of the point of ``path`` (M, d) nearest to ``point`` (d,), among ``mask`` if given."""
    d = np.linalg.norm(np.asarray(path) - np.asarray(point), axis=1)
    if mask is not None:
        d = np.where(mask, d, np.inf)
    return int(np.argmin(d))


def path_variance(paths: np.ndarray, *, n_points: int = 100, trim: float = 0.05,
                  window: int = 10, on: str = "polyline") -> PathVariance:
    """Positional variance along the path (Todorov & Jordan 2002, Methods), paths (trials, T, d).

    The nearest point of a trial to mean point i is searched among the trial's resampled points
    i - window .. i + window only, so that a path passing near an earlier or later part of
    itself is not matched there. ``on="polyline"`` (default) takes the nearest point on the
    segments joining the trial's resampled points; ``"points"`` the nearest resampled point as
    printed. With 100 points the spacing is about 1 % of the path, and the nearest-*point* form
    adds about spacing²/12 of quantization variance along the path to every point (0.03 cm² on
    a 56-cm path, a fifth of the paper's smallest values), which the polyline form does not.
    """
    if on not in ("polyline", "points"):
        raise ValueError(f"on must be 'polyline' or 'points'; got {on!r}")
    if not 0 <= trim < 0.5:
        raise ValueError(f"trim must be in [0, 0.5); got {trim}")
    res = resample_along_path(paths, n_points)
    if res.shape[0] < 2:
        raise ValueError("path_variance needs at least 2 trials")
    mean = res.mean(axis=0)
    s_mean = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(mean, axis=0), axis=1))])
    s = s_mean / s_mean[-1] if s_mean[-1] > 0 else np.linspace(0, 1, n_points)
    var = np.empty(n_points)
    dev2 = np.empty((res.shape[0], n_points))
    for i in range(n_points):
        lo, hi = max(0, i - window), min(n_points, i + window + 1)
        cand = res[:, lo:hi]
        if on == "polyline" and hi - lo >= 2:
            near = _nearest_on_polyline(mean[i], cand)
        else:
            d = np.linalg.norm(cand - mean[i], axis=2)
            near = cand[np.arange(res.shape[0]), np.argmin(d, axis=1)]
        var[i] = near.var(axis=0, ddof=1).sum()
        dev2[:, i] = ((near - near.mean(axis=0)) ** 2).sum(axis=1)
    keep = (s >= trim - 1e-12) & (s <= 1 - trim + 1e-12)
    return PathVariance(s=s, var=var, mean=mean, keep=keep, dev2=dev2)


def modulation_index(pv: PathVariance, middle: float = 0.6) -> float:
    """(max − min) / mean of the variance over the middle ``middle`` of the path (Suppl. §5:
    "the difference between the maximum and minimum variance, divided by the mean variance (all
    computed over the middle 60% of the path)")."""
    lo = (1 - middle) / 2
    sel = (pv.s >= lo) & (pv.s <= 1 - lo)
    v = pv.var[sel]
    return float((v.max() - v.min()) / v.mean())
