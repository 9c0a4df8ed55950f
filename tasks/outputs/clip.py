"""A clip's timing and file: which simulation steps become frames at what frame rate
(:func:`frame_plan`), and frames written to MP4 (H.264 through imageio-ffmpeg) or GIF (Pillow)
through :func:`mjofc.tasks.outputs.results.atomic_write`, so the file is whole or absent
(:func:`write_clip`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable

import numpy as np

from .results import atomic_write

__all__ = ["SUFFIXES", "MAX_FPS", "check_suffix", "frame_plan", "write_clip"]

#: Output formats, chosen by the path's suffix.
SUFFIXES = (".mp4", ".gif")
#: Highest frame rate of a clip when ``fps`` is not given (frames are subsampled to it).
MAX_FPS = 50.0


def check_suffix(path) -> Path:
    """``path`` as a Path whose suffix is one of :data:`SUFFIXES`, else a ValueError."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise ValueError(f"cannot render to {path.name!r}: the suffix must be one of {', '.join(SUFFIXES)}")
    return path


def frame_plan(model, n_steps: int, t, fps, slowdown: float = 1.0):
    """(step indices of the frames, output fps). Real time slowed ``slowdown`` times: each
    frame advances ``stride`` simulation steps with ``stride * dt * slowdown * fps ~= 1``; the
    time step is the median spacing of ``t`` (N,) s, else ``model.opt.timestep``."""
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


def _even_pad(frame: np.ndarray) -> np.ndarray:
    """Pad a frame by one edge pixel where a side is odd (yuv420p needs even sizes)."""
    h, w = frame.shape[:2]
    if h % 2 or w % 2:
        frame = np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    return frame


def write_clip(path, frames: Iterable[np.ndarray], fps: float, *, keep: bool = False):
    """Write ``frames`` (uint8 (height, width, 3) each, consumed as they come) to ``path`` (.mp4
    or .gif) at ``fps``; returns (the path written, the frames as a list when ``keep``, else None)."""
    path = check_suffix(path)
    kept: list[np.ndarray] = []

    def write_mp4(tmp: str) -> None:
        import imageio_ffmpeg

        writer = None
        try:
            for frame in frames:
                if keep:
                    kept.append(frame)
                frame = _even_pad(frame)
                if writer is None:
                    writer = imageio_ffmpeg.write_frames(
                        tmp, (frame.shape[1], frame.shape[0]), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                        macro_block_size=1, ffmpeg_log_level="error", output_params=["-f", "mp4"])
                    writer.send(None)
                writer.send(np.ascontiguousarray(frame))
        finally:
            if writer is not None:
                writer.close()

    def write_gif(tmp: str) -> None:
        from PIL import Image

        kept.extend(frames)
        images = [Image.fromarray(f) for f in kept]
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=max(10, int(round(1000.0 / fps))), loop=0, optimize=False)

    out = atomic_write(path, write_mp4 if path.suffix.lower() == ".mp4" else write_gif)
    return out, (kept if keep else None)
