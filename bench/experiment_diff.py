"""Compare two output folders of ``wrc experiment`` (or any two folders of run logs, recordings and policies) made
by two versions of the code from the same config: are they the same, timing aside?

    python bench/experiment_diff.py BASE NEW [--root PATH ...] [--rename OLD:NEW ...]

Every ``.jsonl`` file (recordings, run logs, ``episodes.jsonl``) is compared record by record as JSON, and every
``.yaml`` file (learned policies) line by line, after three normalisations and nothing else:

- timing fields are dropped (``wall``, ``cpu``, ...) and ``config_hash`` (it covers the config's file paths and the
  content of the files it names);
- the two folders' paths, and each ``--root`` (the two checkouts), are replaced by placeholders in every string;
- each ``--rename OLD:NEW`` maps a string equal to OLD, a ``/OLD.yaml`` in a path, and a policy's ``task: OLD``
  line, to NEW, on both sides (a task renamed between the versions).

``episodes.jsonl`` is compared sorted by job key (jobs finish in any order). Prints a line per differing file and a
summary; exits 1 when anything differs, 0 otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

TIMING = frozenset({"config_hash", "wall", "cpu", "wall_seconds", "cpu_seconds", "elapsed", "real_time",
                    "realtime", "created", "date", "time_wall"})
"""Fields left out of every record."""


class Normaliser:
    """The normalisations of the module doc, for one pair of folders."""

    def __init__(self, roots: list[tuple[str, str]], renames: list[tuple[str, str]]) -> None:
        self.roots, self.renames = roots, renames

    def text(self, value: str) -> str:
        for root, placeholder in self.roots:
            value = value.replace(root, placeholder)
        for old, new in self.renames:
            value = new if value == old else value.replace(f"/{old}.yaml", f"/{new}.yaml")
        return value

    def record(self, value: Any) -> Any:
        if isinstance(value, dict):
            return {self.text(k): self.record(v) for k, v in value.items() if k not in TIMING}
        if isinstance(value, list):
            return [self.record(v) for v in value]
        return self.text(value) if isinstance(value, str) else value

    def yaml_line(self, line: str) -> str:
        line = self.text(line)
        key, sep, value = line.partition(": ")
        if sep and key.strip() == "task":
            value = next((new for old, new in self.renames if value == old), value)
            return f"{key}: {value}"
        return line


def contents(path: Path, norm: Normaliser) -> list[Any]:
    lines = path.read_text(encoding="utf-8").splitlines()
    if path.suffix != ".jsonl":
        return [norm.yaml_line(line) for line in lines]
    records = [norm.record(json.loads(line)) for line in lines if line.strip()]
    if path.name == "episodes.jsonl":
        records.sort(key=lambda r: str(r.get("key")))
    return records


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--root", action="append", default=[], help="a checkout's path, replaced in strings")
    parser.add_argument("--rename", action="append", default=[], metavar="OLD:NEW", help="a renamed name")
    args = parser.parse_args(argv)
    renames = []
    for item in args.rename:
        old, sep, new = item.partition(":")
        if not sep or not old or not new:
            parser.error(f"--rename {item!r}: expected OLD:NEW")
        renames.append((old, new))
    roots = [(str(args.base), "<OUT>"), (str(args.new), "<OUT>")] + [(r, "<ROOT>") for r in args.root]
    norm = Normaliser(roots, renames)
    files = {side: sorted(p.relative_to(folder) for p in folder.rglob("*") if p.suffix in (".jsonl", ".yaml"))
             for side, folder in (("base", args.base), ("new", args.new))}
    differ = 0
    only = sorted(set(map(str, files["base"])) ^ set(map(str, files["new"])))
    if only:
        print(f"files in one folder only: {', '.join(only)}")
        differ += 1
    compared = 0
    for rel in sorted(set(files["base"]) & set(files["new"])):
        a, b = contents(args.base / rel, norm), contents(args.new / rel, norm)
        compared += len(a)
        diffs = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
        if diffs or len(a) != len(b):
            differ += 1
            i = diffs[0] if diffs else min(len(a), len(b))
            print(f"DIFFERS {rel}: {len(diffs)} of {len(a)}/{len(b)} records; the first at {i}:\n"
                  f"  {str(a[i] if i < len(a) else None)[:300]}\n  {str(b[i] if i < len(b) else None)[:300]}")
    same = not differ
    print(f"{len(files['base'])} files, {compared} records compared: "
          + ("identical (timing fields, roots and renames aside)" if same else f"{differ} file(s) differ"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
