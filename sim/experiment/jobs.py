"""The work of an experiment, one job at a time: record (and learn) a demonstration, or run one episode, each by the
job's task plugin (``job["scene"]``, ``sim.taskplugin``); the helpers every task's jobs share.

A job is a JSON-ready dict and so is its result, so a job runs the same in a local worker process and on a Ray
cluster node. Each job builds its own world (an :class:`~sim.panel_installation.episode.Episode` costs ~50 ms to build;
reusing one across episodes is not bit-for-bit repeatable, and results must not depend on which worker ran what before).
Policies travel as text (a cluster node need not see the experiment folder); recordings and run logs are written
to the paths the job names.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.taskplugin import plugin


def run_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """Run one job; never raises for a problem inside the job (it becomes the result's ``error``)."""
    start = time.perf_counter()
    try:
        if job["kind"] == "record":
            result = plugin(job["scene"]).record_job(job)
        elif job["kind"] == "episode":
            result = plugin(job["scene"]).episode_job(job)
        else:
            raise ValueError(f"unknown job kind {job['kind']!r}")
    except Exception as err:  # noqa: BLE001 - a job's failure is data for the results, not a crash of the run
        result = {"success": False, "class": "error", "why": f"{type(err).__name__}: {err}",
                  "traceback": traceback.format_exc(limit=6)[-2000:]}
    result["wall"] = round(time.perf_counter() - start, 3)
    return result


_POLICY_CACHE: dict[str, str] = {}


def policy_file(text: str) -> str:
    """The policy text as a file in this process's temporary folder (written once per distinct text)."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    if digest not in _POLICY_CACHE:
        folder = Path(tempfile.gettempdir()) / f"wrc-experiment-{os.getpid()}"
        folder.mkdir(parents=True, exist_ok=True)
        target = folder / f"{digest}.yaml"
        target.write_text(text, encoding="utf-8")
        _POLICY_CACHE[digest] = str(target)
    return _POLICY_CACHE[digest]


def policy_error(err: ValueError) -> dict[str, Any]:
    """The result of an episode job whose policy does not compile (``err``: the compiler's problems, one a line)."""
    problems = "; ".join(line.strip() for line in str(err).splitlines() if line.strip())
    return {"success": False, "class": "policy_error", "why": f"the policy does not compile: {problems}"[:600]}


def stop_scale(job: Mapping[str, Any]) -> float | None:
    """The job's ``robot.stop_limits_scale`` (None: the robot's own stop limits)."""
    scale = (job.get("robot") or {}).get("stop_limits_scale")
    return None if scale is None else float(scale)


def kept_runlog(job: Mapping[str, Any], log_path: Path, success: bool) -> str | None:
    """The run log's path if the job's ``keep_runlogs`` (``all``, ``failures``: the default, ``none``) keeps it; else
    the file is deleted and None."""
    keep = job.get("keep_runlogs", "failures")
    if keep == "none" or (keep == "failures" and success):
        log_path.unlink(missing_ok=True)
        return None
    return str(log_path)


