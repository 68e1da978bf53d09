"""Where the segmentation render's CPU time goes: its fixed cost, each entity's share, and what leaving out the
shapes outside the view would save.

    python bench/bench_camera.py [--subject 4] [--seed 21] [--panels 1] [--every 20] [--repeat 5] [--top 12]

Runs one panel-task episode with ``wrc run`` (the segmentation camera, the default). On every ``--every``-th camera
frame, with the world as it is at that instant, the frame's render (``Perception.capture``) is timed again, each
timing the mean CPU time of ``--repeat`` renders:

- **full**: the render as the episode makes it;
- **empty**: every visual shape hidden (alpha 0: TinyRenderer skips such a shape), the render's fixed cost;
- **culled**: the shapes whose bounding box lies wholly outside one side plane of the view pyramid (widened by one
  pixel each way) hidden. The frame counts as *identical* when its segmentation mask and depth equal the full
  render's, element for element;
- **per entity**: only that entity's shapes shown, less the empty render: what drawing it costs (its triangles and
  the pixels it covers).

The colours are restored after each timing, and the frame the episode uses is the first, untouched render, so the
episode runs as it would without the benchmark (its outcome line is printed). CPU time, so a shared machine's
waiting is not counted.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import shutil
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

Shape = tuple[int, int, int, tuple[float, float, float, float]]
"""One visual shape: body, link, its index among the link's shapes, its colour."""


def outside(lo: Sequence[float], hi: Sequence[float], eye: np.ndarray, forward: np.ndarray, up: np.ndarray,
            tan_h: float, tan_v: float) -> bool:
    """Whether the box [lo, hi] lies wholly outside one side plane of the view pyramid with its apex at ``eye``
    (``tan_h``, ``tan_v``: the tangents of the half angles). A box behind the eye is outside too."""
    right = np.cross(forward, up)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) - eye
    depth = corners @ forward
    for axis, tangent in ((right, tan_h), (up, tan_v)):
        across = corners @ axis
        if (across > tangent * depth).all() or (-across > tangent * depth).all():
            return True
    return False


def shapes(p: Any, client: int) -> list[Shape]:
    """Every visual shape in the world."""
    out: list[Shape] = []
    for i in range(p.getNumBodies(physicsClientId=client)):
        body = p.getBodyUniqueId(i, physicsClientId=client)
        index: dict[int, int] = defaultdict(int)
        for data in p.getVisualShapeData(body, physicsClientId=client):
            link = int(data[1])
            out.append((body, link, index[link], tuple(data[7])))
            index[link] += 1
    return out


@contextlib.contextmanager
def hidden(p: Any, client: int, which: list[Shape]) -> Any:
    """``which`` shapes hidden (alpha 0) inside the block, their colours restored after it."""
    for body, link, k, rgba in which:
        p.changeVisualShape(body, link, shapeIndex=k, rgbaColor=[*rgba[:3], 0.0], physicsClientId=client)
    try:
        yield
    finally:
        for body, link, k, rgba in which:
            p.changeVisualShape(body, link, shapeIndex=k, rgbaColor=list(rgba), physicsClientId=client)


def mean_cpu(render: Callable[[], Any], repeat: int) -> float:
    """Mean CPU seconds of ``repeat`` calls of ``render``."""
    start = time.process_time()
    for _ in range(repeat):
        render()
    return (time.process_time() - start) / repeat


class RenderProbe:
    """Wraps ``Perception.capture`` to time the render variants on every ``every``-th frame."""

    def __init__(self, every: int, repeat: int) -> None:
        self.every = every
        self.repeat = repeat
        self.frames = 0
        self.sampled = 0
        self.identical = 0
        self.cpu: dict[str, float] = defaultdict(float)
        self.entity: dict[str, float] = defaultdict(float)
        self.hidden_shapes = 0
        self.all_shapes = 0

    def install(self) -> Callable[[], None]:
        """Wrap the capture; returns the function that unwraps it."""
        import pybullet as p

        from sim.panel_installation.perception import Perception

        capture = Perception.capture
        probe = self

        def probed(perception: Any, frame: Any = None) -> Any:
            frame = frame or perception.camera_frame()
            mask, depth = capture(perception, frame)
            probe.frames += 1
            if probe.frames % probe.every == 0:
                probe.sample(p, perception, frame, lambda: capture(perception, frame), mask, depth)
            return mask, depth

        Perception.capture = probed  # type: ignore[method-assign]

        def restore() -> None:
            Perception.capture = capture  # type: ignore[method-assign]
        return restore

    def sample(self, p: Any, perception: Any, frame: Any, render: Callable[[], Any], mask: np.ndarray,
               depth: np.ndarray) -> None:
        """Time the variants of one frame's render."""
        client = perception.scene.physics.client
        cam = perception.camera
        eye, forward, up = frame
        tan_v = math.tan(math.radians(cam.fov) / 2) * (cam.height + 2) / cam.height
        tan_h = math.tan(math.radians(cam.fov) / 2) * cam.width / cam.height * (cam.width + 2) / cam.width
        every = shapes(p, client)
        out = [s for s in every
               if outside(*p.getAABB(s[0], s[1], physicsClientId=client), eye, forward, up, tan_h, tan_v)]
        self.sampled += 1
        self.all_shapes += len(every)
        self.hidden_shapes += len(out)
        self.cpu["full"] += mean_cpu(render, self.repeat)
        with hidden(p, client, every):
            empty = mean_cpu(render, self.repeat)
        self.cpu["empty"] += empty
        with hidden(p, client, out):
            self.cpu["culled"] += mean_cpu(render, self.repeat)
            culled_mask, culled_depth = render()
        self.identical += int(np.array_equal(mask, culled_mask) and np.array_equal(depth, culled_depth))
        names = perception.scene.entity_of
        by_entity: dict[str, list[Shape]] = defaultdict(list)
        for s in every:
            by_entity[names.get(s[0], f"body {s[0]}")].append(s)
        for entity, own in by_entity.items():
            with hidden(p, client, [s for s in every if s not in own]):
                self.entity[entity] += mean_cpu(render, self.repeat) - empty

    def report(self, top: int) -> str:
        """The figures as text, in ms per sampled frame."""
        n = max(self.sampled, 1)
        full = self.cpu["full"] / n
        lines = [f"{self.sampled} of {self.frames} camera frames sampled; CPU ms per frame (mean of the samples)",
                 f"  {'full render':34s} {1000 * full:7.3f} ms  100.0%",
                 f"  {'empty (every shape hidden)':34s} {1000 * self.cpu['empty'] / n:7.3f} ms  "
                 f"{100 * self.cpu['empty'] / n / full:5.1f}%",
                 f"  {'culled (shapes outside hidden)':34s} {1000 * self.cpu['culled'] / n:7.3f} ms  "
                 f"{100 * self.cpu['culled'] / n / full:5.1f}%   "
                 f"{self.hidden_shapes / n:.1f} of {self.all_shapes / n:.1f} shapes hidden; "
                 f"{self.identical}/{self.sampled} frames identical",
                 "  drawing each entity alone, less the empty render:"]
        for entity, cpu in sorted(self.entity.items(), key=lambda kv: -kv[1])[:top]:
            lines.append(f"    {entity:32s} {1000 * cpu / n:7.3f} ms  {100 * cpu / n / full:5.1f}%")
        return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subject", type=int, default=4)
    parser.add_argument("--seed", type=int, default=21)
    parser.add_argument("--panels", type=int, default=1)
    parser.add_argument("--every", type=int, default=20, help="sample every N-th camera frame (default 20)")
    parser.add_argument("--repeat", type=int, default=5, help="renders per timing (default 5)")
    parser.add_argument("--top", type=int, default=12, help="entities listed (default 12)")
    args = parser.parse_args(argv)
    if args.every < 1 or args.repeat < 1:
        parser.error(f"--every and --repeat must be at least 1, got {args.every} and {args.repeat}")

    from executive.cli import main as wrc

    probe = RenderProbe(args.every, args.repeat)
    restore = probe.install()
    folder = tempfile.mkdtemp(prefix="bench-camera-")
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            code = wrc(["run", "--subject", str(args.subject), "--seed", str(args.seed), "--panels",
                        str(args.panels), "--quiet", "--log", os.path.join(folder, "run.jsonl")])
    finally:
        restore()
        shutil.rmtree(folder, ignore_errors=True)
    print(f"wrc run --subject {args.subject} --seed {args.seed} --panels {args.panels} -> exit {code}: "
          f"{' '.join(out.getvalue().strip().splitlines()[:1])[:200]}")
    print(probe.report(args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
