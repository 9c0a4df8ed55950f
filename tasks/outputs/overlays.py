"""What a rendered trial shows on top of the model's own geometry, added to a MuJoCo scene frame
by frame: other trials as semi-transparent ghosts, the hand trails (line segments along the past
hand paths, one colour per hand), targets and markers (spheres) and the perturbation force at
each hand (an arrow of a fixed length per newton, :func:`force_scale_for`).

Trails, targets, markers and arrows are drawn lifted a little toward a fixed camera, so that the
bodies do not hide them. Arrays are (trials, time, ...), as the simulator's. The caption and the
legend written into the frames are :mod:`.legend`.
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np

__all__ = ["Overlays", "default_camera", "default_hand_sites", "site_paths", "hand_rgba", "force_scale_for",
           "pixels_per_metre", "MAX_TRAIL_POINTS", "FORCE_ARROW_SHARE"]

#: Most points kept in a hand trail (older points are thinned out beyond it).
MAX_TRAIL_POINTS = 300
#: The largest force arrow of a clip spans about this share of the frame height (the scale, a
#: round number of metres per newton, is then fixed for the whole clip).
FORCE_ARROW_SHARE = 0.1

# one trail colour per hand, apart from each other and from the arms' own blue and orange links
HAND_RGBA = np.array([[0.55, 0.05, 0.70, 1.0],    # purple: the first hand site (left_hand)
                      [0.00, 0.50, 0.45, 1.0],    # teal: the second (right_hand)
                      [0.80, 0.45, 0.00, 1.0],
                      [0.35, 0.35, 0.35, 1.0]])
GHOST_ALPHA_TRAIL = 0.4
TARGET_RGBA = np.array([0.1, 0.75, 0.2, 0.65])
FORCE_RGBA = np.array([0.9, 0.1, 0.1, 1.0])
MARKER_RGBA = np.array([0.05, 0.05, 0.05, 1.0])


def default_camera(model) -> str | int:
    """The ``top`` or ``side`` camera if the model has one, else its first camera, else -1
    (MuJoCo's free camera)."""
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
    for preferred in ("top", "side"):
        if preferred in names:
            return preferred
    return 0 if model.ncam else -1


def default_hand_sites(model) -> list[str]:
    """Sites whose name contains ``hand`` (``hand``, ``left_hand``/``right_hand``); if there is
    none, every named site (e.g. ``mass1``, ``mass2`` of the two point masses)."""
    from mjofc import models

    names = [n for n in models.site_names(model) if n]
    hands = [n for n in names if "hand" in n]
    return hands or names


def hand_rgba(h: int) -> np.ndarray:
    """The trail colour (RGBA in [0, 1]) of hand site number ``h``."""
    return HAND_RGBA[h % len(HAND_RGBA)]


def pixels_per_metre(model, data, camera, point, height: int) -> float | None:
    """On-screen pixels per metre at world ``point`` (3,) seen by the fixed camera ``camera``
    (name or id) in a frame ``height`` pixels high; None for the free camera (``data`` holds
    the posture, after ``mj_forward``)."""
    cam = _camera_id(model, camera)
    if cam is None:
        return None
    axis = data.cam_xmat[cam].reshape(3, 3)[:, 2]  # a camera looks along its -z axis
    depth = float(np.dot(data.cam_xpos[cam] - np.asarray(point, float), axis))
    if not depth > 0:
        return None
    return height / (2.0 * depth * np.tan(np.deg2rad(model.cam_fovy[cam]) / 2.0))


def force_scale_for(max_force: float, pixels_per_m: float | None, height: int, extent: float) -> float:
    """A round arrow scale (m/N: 1, 2 or 5 times a power of ten) that draws ``max_force`` (N)
    about :data:`FORCE_ARROW_SHARE` of the frame height long (``pixels_per_m`` on-screen pixels
    per metre; without it, that share of the model's ``extent``)."""
    length = FORCE_ARROW_SHARE * (height / pixels_per_m if pixels_per_m else extent)
    raw = length / max_force
    power = np.floor(np.log10(raw))
    candidates = np.array([1.0, 2.0, 5.0, 10.0]) * 10.0 ** power
    return float(candidates[np.argmin(np.abs(np.log(candidates / raw)))])


def site_paths(model, data, qpos: np.ndarray, site_ids: Sequence[int]) -> np.ndarray:
    """World positions (N, n_sites, 3) of the sites along one trajectory qpos (N, nq)."""
    out = np.empty((qpos.shape[0], len(site_ids), 3))
    for i, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[i] = data.site_xpos[list(site_ids)]
    return out


def _camera_id(model, camera) -> int | None:
    """The id of a fixed camera given by name or id; None for the free camera."""
    if isinstance(camera, str):
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    elif isinstance(camera, (int, np.integer)):
        cam = int(camera)
    else:
        return None
    return cam if 0 <= cam < model.ncam else None


class _Lift:
    """Moves points ``distance`` toward a fixed camera along the line of sight from each point to
    the camera, so that an overlay drawn over the bodies stays exactly where the point is seen;
    the free camera: along +z. ``data`` holds the posture (the camera's place)."""

    def __init__(self, model, data, camera, distance: float):
        cam = _camera_id(model, camera)
        mujoco.mj_forward(model, data)
        self.eye = None if cam is None else data.cam_xpos[cam].copy()
        self.distance = float(distance)

    def __call__(self, points) -> np.ndarray:
        points = np.asarray(points, float)
        if self.eye is None:
            return points + [0.0, 0.0, self.distance]
        sight = self.eye - points
        norm = np.linalg.norm(sight, axis=-1, keepdims=True)
        return points + self.distance * sight / np.where(norm > 0, norm, 1.0)


def _add_geom(scene, gtype, size, pos, mat, rgba) -> bool:
    if scene.ngeom >= scene.maxgeom:
        return False
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(g, int(gtype), np.asarray(size, dtype=float), np.asarray(pos, dtype=float),
                        np.asarray(mat, dtype=float).reshape(9), np.asarray(rgba, dtype=np.float32))
    g.category = mujoco.mjtCatBit.mjCAT_DECOR
    scene.ngeom += 1
    return True


def _add_connector(scene, gtype, width, p0, p1, rgba) -> bool:
    if scene.ngeom >= scene.maxgeom:
        return False
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(g, int(gtype), np.zeros(3), np.zeros(3), np.eye(3).reshape(9),
                        np.asarray(rgba, dtype=np.float32))
    mujoco.mjv_connector(g, int(gtype), float(width), np.asarray(p0, dtype=float), np.asarray(p1, dtype=float))
    g.category = mujoco.mjtCatBit.mjCAT_DECOR
    scene.ngeom += 1
    return True


def _add_trail(scene, points: np.ndarray, rgba, width: float) -> None:
    """Line segments through ``points`` (n, 3), thinned to at most MAX_TRAIL_POINTS."""
    n = points.shape[0]
    if n < 2:
        return
    if n > MAX_TRAIL_POINTS:
        idx = np.unique(np.r_[np.linspace(0, n - 1, MAX_TRAIL_POINTS).round().astype(int), n - 1])
        points = points[idx]
    for a, b in zip(points[:-1], points[1:]):
        if not _add_connector(scene, mujoco.mjtGeom.mjGEOM_LINE, width, a, b, rgba):
            return


class Overlays:
    """The overlays of one clip: trial 0 and ``ghosts`` further trials of ``qpos`` (trials, N, nq).

    ``site_ids``: the hand sites (trails, force arrows); ``targets``, ``markers``, ``forces``:
    None or (trials, N, k, 3) arrays (forces: one vector per hand site); ``camera``: the camera
    the overlays are lifted toward (by 5 % of ``extent``, the model's size); ``size``: the
    frame's (width, height) in pixels, which sets the trail width. ``force_scale`` (m/N): the
    arrow length per newton; None: a round scale for trial 0's largest force
    (:func:`force_scale_for`), kept in ``self.force_scale``. ``data`` is used as scratch.
    """

    def __init__(self, model, data, qpos: np.ndarray, site_ids: Sequence[int], *, ghosts: int, camera,
                 extent: float, size: tuple[int, int], targets=None, markers=None, forces=None, trail: bool = True,
                 force_scale: float | None = None, target_radius: float | None = None, ghost_alpha: float = 0.3):
        self.model, self.qpos, self.site_ids = model, qpos, list(site_ids)
        self.targets, self.markers, self.forces = targets, markers, forces
        self.trail, self.ghost_alpha = trail, ghost_alpha
        self.target_radius = 0.025 * extent if target_radius is None else target_radius
        self.shown = list(range(1 + ghosts))
        paths = {k: site_paths(model, data, qpos[k], self.site_ids) for k in self.shown} if self.site_ids else {}
        self.lift = _Lift(model, data, camera, 0.05 * extent)
        self.hand_paths = {k: self.lift(v) for k, v in paths.items()}
        self.line_width = max(2.0, min(size) / 100.0)
        self.arrow_width = 0.012 * extent
        self.max_force = 0.0
        if forces is not None:
            magnitude = np.linalg.norm(forces[0], axis=-1)
            self.max_force = float(np.max(magnitude, initial=0.0, where=np.isfinite(magnitude)))
        if force_scale is None:
            force_scale = 0.01
            if self.max_force > 0 and 0 in paths:
                data.qpos[:] = qpos[0, 0]
                mujoco.mj_forward(model, data)
                ppm = pixels_per_metre(model, data, camera, paths[0][0].mean(axis=0), size[1])
                force_scale = force_scale_for(self.max_force, ppm, size[1], extent)
        self.force_scale = float(force_scale)
        self._ghost_data = mujoco.MjData(model)
        self._opt, self._pert = mujoco.MjvOption(), mujoco.MjvPerturb()

    def draw(self, scene, i: int) -> None:
        """Add step ``i``'s overlays to ``scene`` (already updated with trial 0 at step ``i``)."""
        model = self.model
        for k in self.shown[1:]:
            self._ghost_data.qpos[:] = self.qpos[k, i]
            mujoco.mj_kinematics(model, self._ghost_data)
            n0 = scene.ngeom
            mujoco.mjv_addGeoms(model, self._ghost_data, self._opt, self._pert, mujoco.mjtCatBit.mjCAT_DYNAMIC, scene)
            for j in range(n0, scene.ngeom):
                scene.geoms[j].rgba[3] *= self.ghost_alpha
        if self.trail:
            for k in self.shown[::-1]:  # trial 0's trails last, over the ghosts'
                for h in range(len(self.site_ids)):
                    rgba = hand_rgba(h) * ([1.0, 1.0, 1.0, 1.0] if k == 0 else [1.0, 1.0, 1.0, GHOST_ALPHA_TRAIL])
                    width = self.line_width if k == 0 else 0.6 * self.line_width
                    _add_trail(scene, self.hand_paths[k][: i + 1, h], rgba, width)
        for arr, radius, rgba in ((self.targets, self.target_radius, TARGET_RGBA),
                                  (self.markers, 0.6 * self.target_radius, MARKER_RGBA)):
            if arr is not None:
                for p in arr[0, i]:
                    if np.all(np.isfinite(p)):
                        _add_geom(scene, mujoco.mjtGeom.mjGEOM_SPHERE, [radius, 0, 0], self.lift(p), np.eye(3), rgba)
        if self.forces is not None:
            for h in range(len(self.site_ids)):
                f = self.forces[0, i, h]
                if np.all(np.isfinite(f)) and np.linalg.norm(f) * self.force_scale > 1e-6:
                    p0 = self.hand_paths[0][i, h]
                    # MuJoCo draws an arrow geom over half of size[2] (shaft to size[2]/3, head to
                    # size[2]/2), so connect to twice the vector for an arrow of length force_scale * |f|.
                    _add_connector(scene, mujoco.mjtGeom.mjGEOM_ARROW, self.arrow_width, p0,
                                   p0 + 2.0 * self.force_scale * f, FORCE_RGBA)
