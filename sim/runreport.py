"""What ``wrc run`` prints once a task's episode has ended, for every task: the verdict with the simulated and wall
time, the oracle's summary, the tree picture when ``--picture`` asks for one; and the command's exit status. Names
no task."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from executive.oracle import summary_line
from executive.runtime import RunResult


def report_run(result: RunResult, what: str, *, started: float, log: str | Path, root: Any,
               picture: str | None) -> int:
    """Print ``result`` of the episode ``what`` (``box hand-over, subject 3, seed 4``) that began at
    ``time.perf_counter()`` = ``started`` and wrote its run log to ``log``; draw the tree ``root`` with its final
    statuses to ``picture`` (PNG/SVG/DOT) when given. Returns 0 when the episode succeeded, else 1."""
    wall = time.perf_counter() - started
    verdict = "success" if result.success else f"failure ({result.outcome.get('reason')})"
    print(f"{verdict}: {what}, {result.sim_time:.1f} s simulated in {wall:.1f} s, {result.ticks} ticks; run log {log}")
    if result.oracle is not None:
        print(summary_line(result.oracle))
    if picture:
        from executive.display import render_tree  # noqa: PLC0415 - drawing only when a picture is asked for

        from executive.commands.output import writing  # noqa: PLC0415

        with writing(picture) as temporary:
            rendered = render_tree(root, temporary)
        print(f"tree picture {picture} (drawn with {rendered.renderer})")
    return 0 if result.success else 1
