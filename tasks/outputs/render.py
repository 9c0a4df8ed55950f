"""Headless rendering of simulated trials to MP4 or GIF.

:func:`render_trials` replays joint trajectories ``qpos`` (trials, N, nq) in a MuJoCo model and
draws, on top of the model's own geometry, the targets (spheres), the perturbation force at each
hand (an arrow), the hand trail (line segments along the past hand path) and, optionally, other
trials as semi-transparent "ghosts". The clip is written through
:func:`mjofc.tasks.outputs.results.atomic_write`, so the file is whole or absent.

Rendering needs an OpenGL backend. :func:`select_gl_backend` picks one (``MUJOCO_GL`` if set,
else the first of ``egl``, ``osmesa`` that works, probed in a subprocess so that a failing
backend cannot break this process) and makes the already-imported ``mujoco`` use it.

Arrays follow the simulator's axis order (trials, time, ...); a single trial may be passed
without the leading trials axis.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from .results import atomic_write

__all__ = ["select_gl_backend", "headless_default", "render_trials", "default_camera", "default_hand_sites",
           "SUFFIXES"]

#: Output formats, chosen by the path's suffix.
SUFFIXES = (".mp4", ".gif")
#: Backends probed, in order, when ``MUJOCO_GL`` is not set.
_CANDIDATES = ("egl", "osmesa")
#: Highest frame rate of a clip when ``fps`` is not given (frames are subsampled to it).
MAX_FPS = 50.0
#: Most points kept in a hand trail (older points are thinned out beyond it).
MAX_TRAIL_POINTS = 300

_INSTALL_HINT = (
    "Install an OpenGL backend and select it with MUJOCO_GL, e.g. on Debian/Ubuntu:\n"
    "  EGL:    apt-get install libegl1 libgl1      then  export MUJOCO_GL=egl\n"
    "  OSMesa: apt-get install libosmesa6          then  export MUJOCO_GL=osmesa"
)

_PROBE_CODE = """
import mujoco
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size="0.1"/></worldbody></mujoco>')
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
r = mujoco.Renderer(m, 16, 16)
r.update_scene(d)
img = r.render()
assert img.shape == (16, 16, 3)
r.close()
print("MJOFC_GL_OK")
"""

_selected: str | None = None
_probe_cache: dict[str, tuple[bool, str]] = {}


# --------------------------------------------------------------------------- GL backend


def _probe(backend: str, timeout: float = 60.0) -> tuple[bool, str]:
    """Try to render a 16x16 frame with ``MUJOCO_GL=backend`` in a fresh Python process.

    Returns (works, diagnostic text). Cached per backend for the life of this process."""
    if backend in _probe_cache:
        return _probe_cache[backend]
    env = dict(os.environ)
    env["MUJOCO_GL"] = backend
    if backend != "egl" and env.get("PYOPENGL_PLATFORM", "").lower() == "egl":
        env.pop("PYOPENGL_PLATFORM")
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _PROBE_CODE],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
        ok = proc.returncode == 0 and "MJOFC_GL_OK" in proc.stdout
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        result = (ok, "ok" if ok else " | ".join(tail) or f"exit status {proc.returncode}")
    except (OSError, subprocess.TimeoutExpired) as exc:
        result = (False, f"{type(exc).__name__}: {exc}")
    _probe_cache[backend] = result
    return result


def headless_default() -> str | None:
    """On a Linux machine without a display and with ``MUJOCO_GL`` unset, set ``MUJOCO_GL`` to a
    headless backend whose library is installed (EGL, else OSMesa), so that importing dm_control
    does not try GLFW (which needs a display and prints an error). An explicit ``MUJOCO_GL`` or
    a display is left alone. Cheap (a library lookup, no probe): called before dm_control is
    imported. Returns the backend set, or None."""
    if (os.environ.get("MUJOCO_GL") or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            or not sys.platform.startswith("linux")):
        return None
    import ctypes.util

    for backend, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if ctypes.util.find_library(lib):
            os.environ["MUJOCO_GL"] = backend
            return backend
    return None


def _activate(backend: str) -> None:
    """Make an already-imported ``mujoco`` use ``backend`` for new ``mujoco.Renderer``\\ s.

    ``mujoco`` reads ``MUJOCO_GL`` once, when it is first imported (mujoco 4 imports its GL
    context module with the package). If it was imported under another setting (for example
    with ``MUJOCO_GL`` unset, which means GLFW and needs a display), the context class that
    ``mujoco.Renderer`` instantiates is swapped for the selected backend's."""
    if "mujoco" not in sys.modules:
        return  # it will read os.environ["MUJOCO_GL"] when imported
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # other mujoco layouts: nothing we can safely patch
        return
    current = str(getattr(gl_context, "_MUJOCO_GL", "")).lower().strip()
    if current == backend:
        return
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend in ("glfw", "glx", "enable", "enabled", "on", "true", "1"):
        from mujoco.glfw import GLContext
    else:
        return
    gl_context.GLContext = GLContext
    gl_context._MUJOCO_GL = backend
    import mujoco

    mujoco.GLContext = GLContext


def select_gl_backend() -> str:
    """Choose the OpenGL backend for headless rendering and return its name.

    ``MUJOCO_GL`` is used when it is set; otherwise ``egl`` and then ``osmesa`` are probed, each
    by rendering a tiny frame in a subprocess (so a broken backend cannot poison this process),
    and the first that works is written to ``os.environ["MUJOCO_GL"]``. The choice is cached and
    applied to ``mujoco`` even if it was imported before (see :func:`_activate`).

    Raises ``RuntimeError`` naming the packages to install when no backend works.
    """
    global _selected
    if _selected is not None and os.environ.get("MUJOCO_GL", "").lower().strip() == _selected:
        return _selected
    env = os.environ.get("MUJOCO_GL", "").lower().strip()
    if env:
        choice = env
    else:
        failures = []
        choice = None
        for backend in _CANDIDATES:
            ok, why = _probe(backend)
            if ok:
                choice = backend
                break
            failures.append(f"  {backend}: {why}")
        if choice is None:
            raise RuntimeError(
                "no headless OpenGL backend works for MuJoCo rendering "
                "(MUJOCO_GL is not set; tried egl, osmesa):\n"
                + "\n".join(failures)
                + "\n"
                + _INSTALL_HINT
            )
        os.environ["MUJOCO_GL"] = choice
    _activate(choice)
    _selected = choice
    return choice


# --------------------------------------------------------------------------- helpers


def default_camera(model) -> str | int:
    """The ``top`` or ``side`` camera if the model has one, else its first camera, else -1
    (MuJoCo's free camera)."""
    import mujoco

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


def _as_trials(a, ndim: int, name: str) -> np.ndarray:
    """``a`` with a leading trials axis: arrays of ``ndim - 1`` dimensions are one trial."""
    a = np.asarray(a, dtype=float)
    if a.ndim == ndim - 1:
        a = a[None]
    if a.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} (or {ndim - 1}) dimensions, got shape {a.shape}")
    return a


def _points_per_step(a, n_trials: int, n_steps: int, name: str) -> np.ndarray:
    """Targets or forces as (trials, N, k, 3). Accepted: (trials, N, k, 3), (trials, N, 3)
    (k = 1), (N, k, 3) with a single trial; (trials, k, 3) or (k, 3) are constant in time.
    A single trial or a constant is broadcast."""
    a = np.asarray(a, dtype=float)
    if a.shape[-1:] != (3,):
        raise ValueError(f"{name} must end with an axis of 3 (x, y, z), got shape {a.shape}")
    if a.ndim == 4:
        pass
    elif a.ndim == 3 and a.shape[0] == n_trials and a.shape[1] == n_steps:
        a = a[:, :, None, :]
    elif a.ndim == 3 and a.shape[0] == n_steps:
        a = a[None]
    elif a.ndim == 3 and a.shape[0] == n_trials:
        a = a[:, None]
    elif a.ndim == 2:
        a = a[None, None]
    elif a.ndim == 1:
        a = a[None, None, None]
    else:
        raise ValueError(f"cannot interpret {name} of shape {a.shape}")
    if a.shape[0] not in (1, n_trials) or a.shape[1] not in (1, n_steps):
        raise ValueError(
            f"{name} of shape {a.shape} does not match {n_trials} trial(s) of {n_steps} steps"
        )
    return np.broadcast_to(a, (n_trials, n_steps) + a.shape[2:])


def _frame_plan(model, n_steps: int, t, fps, slowdown: float = 1.0):
    """(step indices of the frames, output fps). Real time slowed ``slowdown`` times: each
    frame advances ``stride`` simulation steps with ``stride * dt * slowdown * fps ~= 1``."""
    if not (isinstance(slowdown, (int, float, np.integer, np.floating)) and math.isfinite(slowdown)
            and slowdown > 0):
        raise ValueError(f"slowdown must be a finite number > 0 (video seconds per simulated second); "
                         f"got {slowdown!r}")
    if t is not None:
        t = np.asarray(t, dtype=float).reshape(-1)
        if t.shape[0] != n_steps:
            raise ValueError(f"t has {t.shape[0]} samples but qpos has {n_steps} steps")
        dt = float(np.median(np.diff(t))) if n_steps > 1 else float(model.opt.timestep)
    else:
        dt = float(model.opt.timestep)
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"time step must be positive, got {dt}")
    rate = 1.0 / (dt * float(slowdown))  # simulation steps per second of video
    if fps is None:
        stride = max(1, math.ceil(rate / MAX_FPS - 1e-9))
        fps = rate / stride
    else:
        fps = float(fps)
        if not fps > 0:
            raise ValueError(f"fps must be positive, got {fps}")
        stride = max(1, round(rate / fps))
    steps = np.arange(0, n_steps, stride)
    return steps, fps


def _add_geom(scene, gtype, size, pos, mat, rgba) -> bool:
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return False
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        g,
        int(gtype),
        np.asarray(size, dtype=float),
        np.asarray(pos, dtype=float),
        np.asarray(mat, dtype=float).reshape(9),
        np.asarray(rgba, dtype=np.float32),
    )
    g.category = mujoco.mjtCatBit.mjCAT_DECOR
    scene.ngeom += 1
    return True


def _add_connector(scene, gtype, width, p0, p1, rgba) -> bool:
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return False
    g = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(g, int(gtype), np.zeros(3), np.zeros(3), np.eye(3).reshape(9),
                        np.asarray(rgba, dtype=np.float32))
    mujoco.mjv_connector(g, int(gtype), float(width), np.asarray(p0, dtype=float),
                         np.asarray(p1, dtype=float))
    g.category = mujoco.mjtCatBit.mjCAT_DECOR
    scene.ngeom += 1
    return True


def _toward_camera(model, data, camera, distance: float) -> np.ndarray:
    """The world offset ``distance`` toward a fixed camera (its optical axis points away from
    its +z axis), for overlays drawn over the bodies; zero for the free camera."""
    import mujoco

    if isinstance(camera, str):
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    elif isinstance(camera, (int, np.integer)):
        cam = int(camera)
    else:
        return np.zeros(3)
    if not 0 <= cam < model.ncam:
        return np.zeros(3)
    mujoco.mj_forward(model, data)
    return distance * data.cam_xmat[cam].reshape(3, 3)[:, 2]


def _add_trail(scene, points: np.ndarray, rgba, width: float) -> None:
    """Line segments through ``points`` (n, 3), thinned to at most MAX_TRAIL_POINTS."""
    import mujoco

    n = points.shape[0]
    if n < 2:
        return
    if n > MAX_TRAIL_POINTS:
        idx = np.unique(np.r_[np.linspace(0, n - 1, MAX_TRAIL_POINTS).round().astype(int), n - 1])
        points = points[idx]
    for a, b in zip(points[:-1], points[1:]):
        if not _add_connector(scene, mujoco.mjtGeom.mjGEOM_LINE, width, a, b, rgba):
            return


def _site_paths(model, data, qpos: np.ndarray, site_ids: Sequence[int]) -> np.ndarray:
    """World positions (N, n_sites, 3) of the sites along one trajectory qpos (N, nq)."""
    import mujoco

    out = np.empty((qpos.shape[0], len(site_ids), 3))
    for i, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[i] = data.site_xpos[list(site_ids)]
    return out


def _even_pad(frame: np.ndarray) -> np.ndarray:
    """Pad a frame by one edge pixel where a side is odd (yuv420p needs even sizes)."""
    h, w = frame.shape[:2]
    if h % 2 or w % 2:
        frame = np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    return frame


# --------------------------------------------------------------------------- rendering


def render_trials(
    model,
    qpos,
    path,
    *,
    fps: float | None = None,
    t=None,
    camera=None,
    size: tuple[int, int] = (480, 480),
    hand_sites: Sequence[str] | None = None,
    targets=None,
    forces=None,
    trail: bool = True,
    ghosts: int = 0,
    force_scale: float = 0.01,
    target_radius: float | None = None,
    ghost_alpha: float = 0.3,
    shadows: bool = False,
    slowdown: float = 1.0,
    markers=None,
    return_frames: bool = False,
):
    """Render trial 0 of ``qpos`` (and ``ghosts`` further trials, faint) to ``path``.

    Parameters
    ----------
    model : mujoco.MjModel (or dm_control ``physics.model``)
    qpos : (trials, N, nq) joint positions at each step (or (N, nq) for one trial).
    path : output file; ``.mp4`` (H.264 through imageio-ffmpeg) or ``.gif`` (Pillow).
    fps : frame rate of the clip. Default: real time from ``t`` (or ``model.opt.timestep``),
        frames subsampled so that the rate is at most 50 fps. With ``fps`` given, every
        ``round(rate / fps)``-th step is a frame (still about real time).
    t : (N,) time of each step in seconds (optional; only its spacing is used).
    camera : camera name, id or ``mujoco.MjvCamera``; default :func:`default_camera`
        (``top`` for the planar plants, ``side`` for the pole).
    size : (width, height) in pixels. The model's offscreen buffer is enlarged on a copy of the
        model when needed.
    hand_sites : site names whose paths form the trails and where forces act; default
        :func:`default_hand_sites`.
    targets : (trials, N, n_targets, 3) target positions in world coordinates; also accepted
        (trials, N, 3), (N, n_targets, 3), or constant (trials, n_targets, 3) / (n_targets, 3).
        Trial 0's targets are drawn as green spheres of ``target_radius`` (default 2.5 % of the
        model's extent).
    forces : (trials, N, n_hands, 3) perturbation forces (N) at the hands; drawn as red arrows
        from each hand of length ``force_scale`` (m/N) times the force.
    trail : draw the past path of trial 0's hands (and of the ghosts' hands).
    ghosts : how many further trials (1, 2, ...) to draw as semi-transparent copies
        (moving geometry only, alpha ``ghost_alpha``) with their trails.
    shadows : render shadows (and reflections). Off by default: with Mesa's software EGL they
        cost about ten times the rest of a frame.
    slowdown : slow motion: video seconds per simulated second (1: real time; 4: a 0.6-s reach
        plays in 2.4 s).
    markers : points to follow, e.g. the cursor of a one-cursor task, in the shapes accepted
        for ``targets``; trial 0's are drawn as small black spheres.

    Trails, targets, markers and force arrows are drawn lifted a little toward a fixed camera
    (3 % of the model's extent), so that the bodies do not hide them.
    return_frames : also return the frames, a uint8 array (frames, height, width, 3).

    Returns
    -------
    The path written, or ``(path, frames)`` when ``return_frames``.
    """
    import mujoco

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"cannot render to {path.name!r}: the suffix must be one of {', '.join(SUFFIXES)}"
        )
    model = getattr(model, "ptr", model)
    qpos = _as_trials(qpos, 3, "qpos")
    n_trials, n_steps, nq = qpos.shape
    if nq != model.nq:
        raise ValueError(f"qpos has {nq} coordinates per step but the model has nq = {model.nq}")
    if n_steps < 1:
        raise ValueError("qpos has no time steps")
    width, height = (int(s) for s in size)
    if width < 1 or height < 1:
        raise ValueError(f"size must be positive (width, height), got {size}")
    ghosts = int(max(0, min(int(ghosts), n_trials - 1)))
    steps, fps = _frame_plan(model, n_steps, t, fps, slowdown)

    if hand_sites is None:
        hand_sites = default_hand_sites(model)
    elif isinstance(hand_sites, str):
        hand_sites = [hand_sites]
    from mjofc import models

    site_ids = [models.site_id(model, s) for s in hand_sites]
    target_arr = None if targets is None else _points_per_step(targets, n_trials, n_steps, "targets")
    marker_arr = None if markers is None else _points_per_step(markers, n_trials, n_steps, "markers")
    force_arr = None if forces is None else _points_per_step(forces, n_trials, n_steps, "forces")
    if force_arr is not None and force_arr.shape[2] != len(site_ids):
        raise ValueError(
            f"forces have {force_arr.shape[2]} vectors per step but there are "
            f"{len(site_ids)} hand sites ({', '.join(hand_sites) or 'none'})"
        )
    if camera is None:
        camera = default_camera(model)
    extent = float(model.stat.extent) if model.stat.extent > 0 else 1.0
    if target_radius is None:
        target_radius = 0.025 * extent

    select_gl_backend()
    if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
        import copy

        model = copy.deepcopy(model)
        model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(height, model.vis.global_.offheight)
    data = mujoco.MjData(model)
    ghost_data = mujoco.MjData(model)
    opt = mujoco.MjvOption()
    pert = mujoco.MjvPerturb()
    shown = list(range(1 + ghosts))
    hand_paths = {k: _site_paths(model, data, qpos[k], site_ids) for k in shown} if site_ids else {}
    lift = _toward_camera(model, data, camera, 0.03 * extent)
    hand_paths = {k: v + lift for k, v in hand_paths.items()}

    trail_rgba = np.array([0.05, 0.2, 0.75, 1.0])
    ghost_trail_rgba = np.array([0.2, 0.45, 0.95, 0.4])
    target_rgba = np.array([0.1, 0.75, 0.2, 0.65])
    force_rgba = np.array([0.9, 0.1, 0.1, 1.0])
    marker_rgba = np.array([0.05, 0.05, 0.05, 1.0])
    line_width = max(2.0, min(width, height) / 120.0)
    arrow_width = 0.012 * extent

    def frames():
        renderer = mujoco.Renderer(model, height=height, width=width)
        try:
            for i in steps:
                data.qpos[:] = qpos[0, i]
                mujoco.mj_forward(model, data)
                renderer.update_scene(data, camera=camera)
                scene = renderer.scene
                scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(shadows)
                scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = bool(shadows)
                for k in shown[1:]:
                    ghost_data.qpos[:] = qpos[k, i]
                    mujoco.mj_kinematics(model, ghost_data)
                    n0 = scene.ngeom
                    mujoco.mjv_addGeoms(model, ghost_data, opt, pert,
                                        mujoco.mjtCatBit.mjCAT_DYNAMIC, scene)
                    for j in range(n0, scene.ngeom):
                        scene.geoms[j].rgba[3] *= ghost_alpha
                if trail:
                    for k in shown:
                        rgba = trail_rgba if k == 0 else ghost_trail_rgba
                        for h in range(len(site_ids)):
                            _add_trail(scene, hand_paths[k][: i + 1, h], rgba, line_width)
                for arr, radius, rgba in ((target_arr, target_radius, target_rgba),
                                          (marker_arr, 0.6 * target_radius, marker_rgba)):
                    if arr is not None:
                        for p in arr[0, i]:
                            if np.all(np.isfinite(p)):
                                _add_geom(scene, mujoco.mjtGeom.mjGEOM_SPHERE,
                                          [radius, 0, 0], p + lift, np.eye(3), rgba)
                if force_arr is not None:
                    for h in range(len(site_ids)):
                        f = force_arr[0, i, h]
                        if np.all(np.isfinite(f)) and np.linalg.norm(f) * force_scale > 1e-6:
                            p0 = hand_paths[0][i, h]
                            # MuJoCo draws an arrow geom over half of size[2] (shaft to
                            # size[2]/3, head to size[2]/2), so connect to twice the vector
                            # for an arrow of length force_scale * |f|.
                            _add_connector(scene, mujoco.mjtGeom.mjGEOM_ARROW, arrow_width,
                                           p0, p0 + 2.0 * force_scale * f, force_rgba)
                yield renderer.render().copy()
        finally:
            renderer.close()

    kept: list[np.ndarray] = []

    def write_mp4(tmp: str) -> None:
        import imageio_ffmpeg

        writer = None
        try:
            for frame in frames():
                if return_frames:
                    kept.append(frame)
                frame = _even_pad(frame)
                if writer is None:
                    writer = imageio_ffmpeg.write_frames(
                        tmp,
                        (frame.shape[1], frame.shape[0]),
                        fps=fps,
                        codec="libx264",
                        pix_fmt_out="yuv420p",
                        macro_block_size=1,
                        ffmpeg_log_level="error",
                        output_params=["-f", "mp4"],
                    )
                    writer.send(None)
                writer.send(np.ascontiguousarray(frame))
        finally:
            if writer is not None:
                writer.close()

    def write_gif(tmp: str) -> None:
        from PIL import Image

        for frame in frames():
            kept.append(frame)
        images = [Image.fromarray(f) for f in kept]
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=max(10, int(round(1000.0 / fps))),
            loop=0,
            optimize=False,
        )

    out = atomic_write(path, write_mp4 if suffix == ".mp4" else write_gif)
    if return_frames:
        return out, np.stack(kept)
    return out
