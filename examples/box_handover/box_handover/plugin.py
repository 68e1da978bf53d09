"""The box hand-over as a task plugin (``sim.taskplugin``), registered in this package's ``pyproject.toml`` under
``wrc.tasks``. Its task files lie in ``box_handover/tasks/``, its shipped demonstration, policy, guards and perception
in ``box_handover/policy/``. Heavy imports happen inside the methods: ``wrc tasks`` loads this module without
PyBullet.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.taskplugin import TaskInfo, TaskPlugin


class BoxHandover(TaskPlugin):
    """A fixed KUKA iiwa takes a box from a simulated worker and sets it on a shelf."""

    name = "box_handover"
    description = "a fixed KUKA iiwa takes a box from a simulated worker's hands and sets it on a shelf"
    task_package = "box_handover"
    task_folder = "tasks"

    def info(self, task: str | Path) -> TaskInfo:
        from box_handover.task import load_handover_task

        loaded = load_handover_task(task)
        return TaskInfo(tick_hz=loaded.tick_hz, demonstrations=True, subjects=True,
                        run_options=frozenset({"policy", "subject"}))

    def shipped_policies(self, task: str | Path) -> str:
        return str(self.shipped("policy.yaml"))

    def record_main(self, args: argparse.Namespace) -> int:
        from box_handover.episode import record_main

        return record_main(args)

    def run_main(self, args: argparse.Namespace) -> int:
        from box_handover.episode import run_main

        return run_main(args)

    def record_job(self, job: Mapping[str, Any]) -> dict[str, Any]:
        from box_handover.jobs import record_job

        return record_job(job)

    def episode_job(self, job: Mapping[str, Any]) -> dict[str, Any]:
        from box_handover.jobs import episode_job

        return episode_job(job)
