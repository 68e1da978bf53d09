"""Compare two run logs of the same episode, record by record, without the oracle's fields and timing fields.

    python bench/runlog_diff.py A.jsonl B.jsonl

The oracle (``executive.oracle``) only observes: a run log written with it must equal one written without it once
its ``oracle`` tick fields and its ``oracle`` record are left out (and wall-clock fields, which differ between any
two runs). Prints the first differences and exits 1 if there are any, 0 otherwise.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from typing import Any

IGNORED = frozenset({"oracle", "wall", "wall_seconds", "elapsed"})
"""Fields left out of every record: the oracle's, and wall-clock timings."""


def records(path: str) -> Iterator[dict[str, Any]]:
    """The run log's records without the oracle's record and the ignored fields."""
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, 1):
            try:
                rec = json.loads(line)
            except ValueError as err:
                raise ValueError(f"{path}:{number}: not a JSON record ({err})") from err
            if rec.get("kind") == "oracle":
                continue
            yield {k: v for k, v in rec.items() if k not in IGNORED}


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    a, b = (list(records(p)) for p in argv)
    shown = 0
    for i, (x, y) in enumerate(zip(a, b), 1):
        if x != y:
            keys = sorted(k for k in set(x) | set(y) if x.get(k) != y.get(k))
            print(f"record {i}: differs in {', '.join(keys)}")
            shown += 1
            if shown >= 10:
                break
    if len(a) != len(b):
        print(f"{argv[0]}: {len(a)} records, {argv[1]}: {len(b)} (without the oracle's)")
    same = not shown and len(a) == len(b)
    print(f"{'identical' if same else 'different'}: {len(a)} records compared")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
