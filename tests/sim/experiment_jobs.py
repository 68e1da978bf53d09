"""Job functions for the engine tests (imported by name in the worker processes)."""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from typing import Any


def test_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """``action``: ``ok`` returns at once, ``sleep`` sleeps ``seconds``, ``crash`` kills its own process."""
    action = job["action"]
    if action == "sleep":
        time.sleep(float(job["seconds"]))
    elif action == "crash":
        os._exit(3)
    return {"success": True, "class": "success", "pid": os.getpid(), "echo": job["key"]}
