"""Pictures of the world: PNG files of the scene and of the robot camera's view, and a recording replayed.

PNGs are written by matplotlib (a dependency), through :func:`matplotlib.image.imsave`.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from sim.panel_installation.episode import Episode
from sim.physics import pybullet as p


def write_png(path: str | os.PathLike[str], image: np.ndarray) -> Path:
    """Write an (h, w, 3) uint8 RGB image (a fourth channel is dropped) as PNG; returns the path."""
    from matplotlib.image import imsave

    out = Path(path)
    imsave(out, np.ascontiguousarray(image[:, :, :3], dtype=np.uint8), format="png")
    return out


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
