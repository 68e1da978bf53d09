"""Pictures of the world: PNG files of the scene and of the robot camera's view, and a recording replayed.

PNGs are written by a tiny pure-Python writer (zlib + struct), so no imaging library is needed.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pybullet as p

from sim.episode import Episode


def write_png(path: str | os.PathLike[str], image: np.ndarray) -> Path:
    """Write an (h, w, 3) uint8 RGB image as PNG."""
    img = np.ascontiguousarray(image[:, :, :3], dtype=np.uint8)
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    out = Path(path)
    out.write_bytes(png)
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
