"""Headless rendering of trials to MP4/GIF (mjofc.tasks.outputs.render)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco's rendering is first used

import mujoco
import numpy as np
import pytest

from mjofc import models
from mjofc.tasks.outputs import render

SIZE = (160, 160)
N = 10
DT = 0.02  # 50 Hz: every step is a frame


@pytest.fixture(scope="module")
def arm():
    return models.load("two_link_arm")


@pytest.fixture(scope="module")
def qpos(arm):
    """(3 trials, N, 2): the start posture moving to another posture; trials 1, 2 offset."""
    q0 = np.array(arm.key("start").qpos)
    q1 = q0 + np.array([0.7, -0.9])
    s = np.linspace(0.0, 1.0, N)[:, None]
    q = q0 + s * (q1 - q0)
    return np.stack([q, q + [0.15, 0.0], q - [0.15, 0.0]])


def _red(frames):
    f = frames.astype(int)
    return (f[..., 0] > 150) & (f[..., 1] < 80) & (f[..., 2] < 80)


def _green(frames):
    f = frames.astype(int)
    return (f[..., 1] > 120) & (f[..., 0] < 100) & (f[..., 2] < 100)


def test_select_gl_backend_returns_a_backend():
    name = render.select_gl_backend()
    assert isinstance(name, str) and name
    assert os.environ["MUJOCO_GL"] == name


def test_select_gl_backend_probes_when_unset(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL")
    monkeypatch.setattr(render, "_selected", None)
    try:
        name = render.select_gl_backend()
        assert name in ("egl", "osmesa")
        assert os.environ["MUJOCO_GL"] == name
        assert render._probe_cache[name][0]
    finally:
        monkeypatch.undo()
        render._selected = None
        render.select_gl_backend()


def test_mp4_and_gif(arm, qpos, tmp_path):
    t = np.arange(N) * DT
    mp4, frames = render.render_trials(arm, qpos, tmp_path / "clip.mp4", t=t, size=SIZE,
                                       return_frames=True)
    assert mp4 == tmp_path / "clip.mp4" and mp4.stat().st_size > 0
    assert frames.shape == (N, SIZE[1], SIZE[0], 3) and frames.dtype == np.uint8
    assert all(f.std() > 10 for f in frames)  # not blank
    diffs = [np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames[:-1], frames[1:])]
    assert min(diffs) > 0.05  # the arm moves between every pair of frames

    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(reader)
    assert tuple(meta["size"]) == SIZE
    assert sum(1 for _ in reader) == N

    gif = render.render_trials(arm, qpos, tmp_path / "clip.gif", t=t, size=SIZE)
    assert gif.stat().st_size > 0
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames == N and im.size == SIZE
    # written through atomic_write: no temporary files left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.gif", "clip.mp4"]


def test_targets_forces_ghosts(arm, qpos, tmp_path):
    t = np.arange(N) * DT
    targets = np.broadcast_to([[0.15, 0.45, 0.0]], (3, N, 1, 3))
    forces = np.zeros((3, N, 1, 3))
    forces[:, :, 0, 0] = 15.0  # 15 N along +x: a 0.15 m arrow
    _, plain = render.render_trials(arm, qpos[:1], tmp_path / "plain.gif", t=t, size=SIZE,
                                    trail=False, return_frames=True)
    _, drawn = render.render_trials(arm, qpos, tmp_path / "drawn.gif", t=t, size=SIZE,
                                    targets=targets, forces=forces, ghosts=2, trail=True,
                                    return_frames=True)
    assert drawn.shape == plain.shape
    assert _red(drawn).sum() > _red(plain).sum() + 10 * N  # force arrows (~0.15 m = 20 px)
    assert _green(drawn).sum() > _green(plain).sum() + 5 * N  # target spheres
    assert np.abs(drawn.astype(int) - plain.astype(int)).mean() > 1.0  # ghosts, trails
    # the trail grows: the last frame holds more trail than the first
    assert (drawn[-1] != plain[-1]).any(axis=-1).sum() > (drawn[0] != plain[0]).any(axis=-1).sum()


def test_markers_are_black_spheres_drawn_over_the_bodies(arm, qpos, tmp_path):
    """A marker (e.g. a one-cursor task's cursor) at the hand: drawn, and not hidden by the
    forearm it sits on (overlays are lifted toward the camera)."""
    t = np.arange(N) * DT
    _, plain = render.render_trials(arm, qpos[:1], tmp_path / "p.gif", t=t, size=SIZE, trail=False,
                                    return_frames=True)
    hand = render._site_paths(arm, mujoco.MjData(arm), qpos[0], [mujoco.mj_name2id(arm, mujoco.mjtObj.mjOBJ_SITE, "hand")])
    _, marked = render.render_trials(arm, qpos[:1], tmp_path / "m.gif", t=t, size=SIZE, trail=False,
                                     markers=hand[:, 0], return_frames=True)
    dark = lambda f: (f.max(axis=-1) < 40).sum()  # noqa: E731  (near-black pixels)
    assert all(dark(m) > dark(p) + 20 for m, p in zip(marked, plain))


def test_default_fps_subsamples_to_50(arm):
    steps, fps = render._frame_plan(arm, 1000, np.arange(1000) * 0.001, None)
    assert fps == pytest.approx(50.0) and np.array_equal(steps, np.arange(0, 1000, 20))
    steps, fps = render._frame_plan(arm, 10, None, None)  # model timestep 0.01 s
    assert fps == pytest.approx(50.0) and len(steps) == 5
    steps, fps = render._frame_plan(arm, 100, None, 25)
    assert fps == 25 and len(steps) == 25


def test_slowdown_stretches_the_clip(arm):
    # 1-ms steps at 4x slow motion: 250 steps per video second, every 5th step at 50 fps
    steps, fps = render._frame_plan(arm, 1000, np.arange(1000) * 0.001, None, 4.0)
    assert fps == pytest.approx(50) and np.array_equal(steps, np.arange(0, 1000, 5))
    assert len(steps) / fps == pytest.approx(4 * 1.0)  # 1 s simulated -> 4 s of video
    steps, fps = render._frame_plan(arm, 60, None, None, 4.0)  # 10-ms steps: 25 fps, every step
    assert fps == pytest.approx(25) and len(steps) == 60
    for bad in (0, -1, float("nan"), "4"):
        with pytest.raises(ValueError, match="slowdown must be a finite number > 0"):
            render._frame_plan(arm, 60, None, None, bad)


def test_size_is_width_height_and_buffer_grows(arm, qpos, tmp_path):
    # wider than the model's 640-pixel offscreen buffer
    _, frames = render.render_trials(arm, qpos[0, :2], tmp_path / "wide.gif", size=(700, 48),
                                     fps=100, return_frames=True)
    assert frames.shape == (2, 48, 700, 3)
    assert arm.vis.global_.offwidth == 640  # the caller's model is unchanged


def test_pole_uses_side_camera(tmp_path):
    pole = models.load("telescopic_pole", M=3)
    assert render.default_camera(pole) == "side"
    q = np.array(pole.key("start").qpos)
    qs = np.stack([q, q + 0.05])
    out, frames = render.render_trials(pole, qs, tmp_path / "pole.mp4", size=(96, 96), fps=100,
                                       return_frames=True)
    assert out.stat().st_size > 0 and frames.shape[0] == 2 and frames.std() > 5


def test_bad_suffix_raises(arm, qpos, tmp_path):
    with pytest.raises(ValueError, match=r"\.mp4.*\.gif"):
        render.render_trials(arm, qpos, tmp_path / "clip.png")
    with pytest.raises(ValueError):
        render.render_trials(arm, qpos, tmp_path / "clip")
    assert not any(tmp_path.iterdir())
