"""Replay frames carry their simulated time: the caption is drawn into the frame, which keeps its size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.panel_installation import snapshot


@pytest.mark.parametrize("seconds, caption", [(0.0, "t = 0.0 s"), (12.04, "t = 12.0 s"), (149.96, "t = 150.0 s")])
def test_the_time_caption(seconds: float, caption: str) -> None:
    assert snapshot.time_caption(seconds) == caption


@pytest.mark.parametrize("width, height", [(320, 240), (640, 480)])
def test_a_captioned_frame_keeps_its_size_and_shows_the_caption(tmp_path: Path, width: int, height: int) -> None:
    from matplotlib.image import imread

    image = np.full((height, width, 3), (40, 90, 160), dtype=np.uint8)
    plain = imread(snapshot.write_png(tmp_path / "plain.png", image))
    framed = imread(snapshot.write_png(tmp_path / "framed.png", image, caption=snapshot.time_caption(12.0)))
    assert plain.shape[:2] == framed.shape[:2] == (height, width)
    changed = (np.abs(framed[:, :, :3] - plain[:, :, :3]) > 0.1).any(axis=-1)
    rows, cols = np.nonzero(changed)
    assert changed.sum() > 200  # the caption's box and text ...
    assert rows.max() < height / 4 and cols.max() < width / 2  # ... in the top left corner only
    assert np.allclose(framed[height // 2:, :, :3], plain[height // 2:, :, :3])  # the picture itself untouched
