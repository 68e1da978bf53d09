"""`wrc record --interactive` as a person at a terminal uses it: keys typed while the stream stays open. The
safety layer holds a call towards the worker, and the session ends cleanly, with no leak report from the bindings."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path


def test_an_interactive_session_is_guarded_and_ends_cleanly(tmp_path: Path) -> None:
    out = tmp_path / "demo.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "record", "--interactive", "-o", str(out)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdin is not None
    try:
        proc.stdin.write("p\n")  # position at once, while the worker walks past the robot
        proc.stdin.flush()
        time.sleep(4.0)
        proc.stdin.write("q\n")
        proc.stdin.flush()
        proc.wait(timeout=120)  # the terminal stays open: the reader thread is still blocked on it
        stdout, stderr = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert proc.returncode in (0, 1), stderr
    assert "leaked" not in stderr and "nanobind" not in stderr
    records = [json.loads(line) for line in out.read_text().splitlines()]
    outcome = records[-1]
    assert outcome["kind"] == "outcome" and outcome["reason"] == "interrupted"
    assert outcome["safety_violations"] == 0
    assert any(r["kind"] == "safety" and r["event"] == "safety_hold" for r in records)
