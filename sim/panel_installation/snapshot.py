"""Pictures of the world: PNG files of the scene and of the robot camera's view, and the frames of a recording
replayed, each with its simulated time.

PNGs are written by matplotlib (a dependency): :func:`matplotlib.image.imsave`, or a figure of the same size when
captioned.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from sim.panel_installation.episode import Episode
from sim.physics import pybullet as p


def write_png(path: str | os.PathLike[str], image: np.ndarray, caption: str | None = None) -> Path:
    """Write an (h, w, 3) uint8 RGB image (a fourth channel is dropped) as PNG, of the same size; ``caption`` (a
    replay frame's simulated time, :func:`time_caption`) is written into its top left corner on a light box."""
    from matplotlib.image import imsave

    out = Path(path)
    rgb = np.ascontiguousarray(image[:, :, :3], dtype=np.uint8)
    if caption is None:
        imsave(out, rgb, format="png")
        return out
    from matplotlib.figure import Figure

    height, width = rgb.shape[:2]
    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    fig.figimage(rgb, 0, 0, origin="upper")
    fig.text(6 / width, 1 - 6 / height, caption, ha="left", va="top", fontsize=max(7.0, height / 26),
             family="DejaVu Sans", fontweight="bold", color="#111111",
             bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": "#666666", "alpha": 0.85})
    fig.savefig(out, format="png", dpi=dpi)
    return out


def time_caption(seconds: float) -> str:
    """The simulated time as a replay frame shows it: ``t = 12.0 s``."""
    return f"t = {seconds:.1f} s"


def scene_image(episode: Episode, width: int = 640, height: int = 480,
                eye: tuple[float, float, float] = (-1.5, -4.5, 3.2),
                target: tuple[float, float, float] = (1.6, -1.0, 0.8)) -> np.ndarray:
    """An overview render of the scene (TinyRenderer)."""
    c = episode.physics.client
    view = p.computeViewMatrix(eye, target, [0, 0, 1], physicsClientId=c)
    proj = p.computeProjectionMatrixFOV(55, width / height, 0.05, 20, physicsClientId=c)
    _, _, rgb, _, _ = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                       flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=c)
    return np.asarray(rgb, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


def camera_image(episode: Episode, scale: int = 4) -> np.ndarray:
    """The robot camera's view, rendered at ``scale`` times its resolution."""
    cam = episode.task.camera
    image, _ = episode.perception.render(cam.width * scale, cam.height * scale, segmentation=False)
    return image
