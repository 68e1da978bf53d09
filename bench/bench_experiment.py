"""Wall time of an experiment config, old and new code on the same machine at the same time.

    python bench/bench_experiment.py experiments/scale.yaml [--first 40] [--baseline-venv /work/venv-base]

The config runs as ``wrc experiment`` (one job each, ``--jobs 1``) under this code's Python and, with
``--baseline-venv``, at the same time under that venv's (its checkout's code): both runs share the machine alike, so
their ratio holds even on a busy one. ``--first N`` runs only the first N subjects of each evaluation set and of
each demonstration set (a slice of the config, written beside it for its relative paths and removed after). Both
runs' ``results.md`` are compared: the same episodes must give the same tables. Prints the wall seconds of each and
the jobs' own seconds (results.md's Cost line), and their ratios.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml


def _first(value: Any, n: int) -> Any:
    """The first ``n`` of a subjects field: ``A..B`` -> ``A..min(B, A+n-1)``; a list -> its first n."""
    if isinstance(value, str) and ".." in value:
        lo, _, hi = value.partition("..")
        return f"{int(lo)}..{min(int(hi), int(lo) + n - 1)}"
    if isinstance(value, list):
        return value[:n]
    return value


def sliced(config: Path, n: int) -> Path:
    """A copy of ``config`` beside it (for its relative paths) with only the first ``n`` subjects of each set."""
    text = config.read_text()
    data = yaml.safe_load(text)
    for key in ("evaluations", "demonstrations"):
        for entry in data.get(key) or []:
            if "subjects" in entry:
                entry["subjects"] = _first(entry["subjects"], n)
    data["name"] = f"{data.get('name', config.stem)}-first{n}"
    schema = text.splitlines()[0] if text.startswith("# yaml-language-server") else ""
    fd, name = tempfile.mkstemp(prefix=f".bench-{config.stem}-", suffix=".yaml", dir=config.parent)
    with os.fdopen(fd, "w") as out:
        out.write((schema + "\n" if schema else "") + yaml.safe_dump(data, sort_keys=False))
    return Path(name)


def start(python: str, config: Path, folder: Path) -> subprocess.Popen[bytes]:
    """``wrc experiment CONFIG -o FOLDER --jobs 1 --quiet`` under ``python`` (its own checkout's code); its standard
    error goes to ``FOLDER.stderr``."""
    code = "import sys; from executive.cli import main; sys.exit(main(sys.argv[1:]))"
    with open(f"{folder}.stderr", "wb") as err:
        return subprocess.Popen([python, "-c", code, "experiment", str(config), "-o", str(folder), "--jobs", "1",
                                 "--quiet"], cwd=tempfile.gettempdir(), stdout=subprocess.DEVNULL, stderr=err)


def _tables(folder: Path) -> str:
    """results.md without what depends on the run's timing."""
    text = (folder / "results.md").read_text() if (folder / "results.md").exists() else ""
    return "\n".join(line for line in text.splitlines()
                     if not re.search(r"wall|seconds|cpu|real.time|×|\bx RT\b|took|elapsed|config hash|hash", line, re.I))


def _job_seconds(folder: Path) -> float:
    """The jobs' own time as results.md's Cost line gives it ("... in 46.2 s of job time")."""
    found = re.search(r"in ([0-9.]+) s of job time", (folder / "results.md").read_text())
    return float(found.group(1)) if found else float("nan")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path)
    parser.add_argument("--first", type=int, help="only the first N subjects of each set")
    parser.add_argument("--baseline-venv", help="also run under this venv's Python (its checkout), at the same time")
    parser.add_argument("--keep", type=Path, help="keep both output folders under this folder")
    args = parser.parse_args(argv)
    config = args.config.resolve()
    if not config.is_file():
        parser.error(f"{args.config}: no such experiment config")
    if args.first is not None and args.first < 1:
        parser.error(f"--first must be at least 1, got {args.first}")
    if args.baseline_venv and not (Path(args.baseline_venv) / "bin" / "python").exists():
        parser.error(f"--baseline-venv {args.baseline_venv}: no bin/python there")
    run_config = sliced(config, args.first) if args.first else config
    root = Path(tempfile.mkdtemp(prefix="bench-experiment-"))
    runs = {"this code": sys.executable}
    if args.baseline_venv:
        runs = {"baseline": str(Path(args.baseline_venv) / "bin" / "python"), **runs}
    try:
        begun = time.monotonic()
        procs = {label: start(python, run_config, root / label.replace(" ", "_")) for label, python in runs.items()}
        walls: dict[str, float] = {}
        while len(walls) < len(procs):
            for label, proc in procs.items():
                if label not in walls and proc.poll() is not None:
                    walls[label] = time.monotonic() - begun
            time.sleep(0.2)
        for label, proc in procs.items():
            if proc.returncode != 0:
                err = Path(f"{root / label.replace(' ', '_')}.stderr").read_text(errors="replace")
                print(f"{label}: wrc experiment exited {proc.returncode}:\n{err[-2000:]}")
                return 1
        jobs = {label: _job_seconds(root / label.replace(" ", "_")) for label in runs}
        print(f"{config.name}{f' (first {args.first} subjects of each set)' if args.first else ''}, --jobs 1 each, "
              f"{len(runs)} at once")
        for label in runs:
            print(f"  {label:10s} wall {walls[label]:8.1f} s   job time {jobs[label]:8.1f} s")
        if len(runs) == 2:
            print(f"  this code / baseline: wall {walls['this code'] / walls['baseline']:.1%}, "
                  f"job time {jobs['this code'] / jobs['baseline']:.1%}")
            same = _tables(root / "baseline") == _tables(root / "this_code")
            print("  results.md: " + ("the same tables" if same else "THE TABLES DIFFER (see --keep)"))
        print((root / "this_code" / "results.md").read_text() if (root / "this_code" / "results.md").exists() else "")
    finally:
        if run_config != config:
            run_config.unlink(missing_ok=True)
        if args.keep:
            args.keep.mkdir(parents=True, exist_ok=True)
            for child in root.iterdir():
                shutil.move(str(child), str(args.keep / child.name))
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
