"""`wrc record --interactive` as a person at a terminal uses it: keys typed while the stream stays open. The
safety layer holds a call towards the worker, and the session ends cleanly, with no leak report from the bindings."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import IO


def _collect(stream: IO[bytes], into: list[bytes]) -> None:
    while chunk := os.read(stream.fileno(), 4096):
        into.append(chunk)


def test_an_interactive_session_is_guarded_and_ends_cleanly(tmp_path: Path) -> None:
    out = tmp_path / "demo.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "record", "--interactive", "-o", str(out)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None and proc.stdout is not None and proc.stderr is not None
    stdout: list[bytes] = []
    stderr: list[bytes] = []
    readers = [threading.Thread(target=_collect, args=(proc.stdout, stdout), daemon=True),
               threading.Thread(target=_collect, args=(proc.stderr, stderr), daemon=True)]
    for reader in readers:
        reader.start()
    try:
        # Type once the session runs (its first status line is out): starting it (imports, the world) takes a few
        # seconds, longer on a busy machine, and keys typed before would all be taken at its first tick.
        deadline = time.monotonic() + 120
        while b"robot: " not in b"".join(stderr) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        # The operator's status (progress) is on standard error, the verdict (the result) on standard output.
        assert b"robot: " in b"".join(stderr), (b"".join(stdout) + b"".join(stderr)).decode(errors="replace")
        proc.stdin.write(b"p\n")  # position at once, while the worker walks past the robot
        proc.stdin.flush()
        time.sleep(4.0)
        proc.stdin.write(b"q\n")
        proc.stdin.flush()
        proc.wait(timeout=120)  # the terminal stays open: the reader thread is still blocked on it
        for reader in readers:
            reader.join(timeout=10)
    finally:
        proc.kill()
    errors = b"".join(stderr).decode(errors="replace")
    assert proc.returncode == 1, errors  # q before the task was done: the recording is kept, the task failed
    assert "leaked" not in errors and "nanobind" not in errors
    records = [json.loads(line) for line in out.read_text().splitlines()]
    outcome = records[-1]
    assert outcome["kind"] == "outcome" and outcome["reason"] == "interrupted"
    assert outcome["safety_violations"] == 0
    assert any(r["kind"] == "safety" and r["event"] == "safety_hold" for r in records)
