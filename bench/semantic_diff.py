"""Compare two recordings (``wrc-demo/1``) or two run logs (``wrc-run/1``) record by record, at the semantic level.

    python bench/semantic_diff.py A.jsonl B.jsonl [--variables]

What is compared, per record kind (the keys that say what happened, not how it was computed):
* ``frame``: time, true relations, observed entities, observed relations;
* ``tick``: time, observed entities, perceived relations, static and dynamic matches, decision, active behaviour,
  guards;
* ``behaviour``, ``event``, ``safety``, ``outcome``: every field.
With ``--variables`` the monitored variables of frames and ticks must be equal too. Headers are not compared (they
name the paths of the files they were made from).

Prints ``identical: N records`` or the first difference (record number, time, key, both values), and exits 0 or 1.
For checking that a change to the simulation's speed does not change what is simulated.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from typing import Any

SEMANTIC_KEYS: dict[str, tuple[str, ...] | None] = {
    "frame": ("t", "relations", "observed", "observed_relations"),
    "tick": ("t", "observed", "relations", "static", "dynamic", "decision", "active", "guards"),
    "behaviour": None,
    "event": None,
    "safety": None,
    "outcome": None,
}
"""Record kind -> the keys compared (None: all of them). Kinds not listed (headers) are skipped."""


def semantic(record: dict[str, Any], variables: bool) -> dict[str, Any]:
    """The part of ``record`` that is compared."""
    keys = SEMANTIC_KEYS[record["kind"]]
    if keys is None:
        return dict(record)
    if variables and "variables" in record:
        keys = (*keys, "variables")
    return {k: record.get(k) for k in keys}


def records(path: str, variables: bool) -> list[dict[str, Any]]:
    """The compared records of a JSON-lines file, in order."""
    with open(path, encoding="utf-8") as f:
        rows = [json.loads(line) for line in f if line.strip()]
    return [semantic(r, variables) | {"kind": r["kind"]} for r in rows if r.get("kind") in SEMANTIC_KEYS]


def first_difference(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> str | None:
    """A one-paragraph description of the first record where ``a`` and ``b`` differ, or None if none does."""
    for i, (ra, rb) in enumerate(itertools.zip_longest(a, b)):
        if ra == rb:
            continue
        if ra is None or rb is None:
            longer, shorter = ("A", "B") if rb is None else ("B", "A")
            extra = ra if rb is None else rb
            return f"{shorter} ends after {i} records; {longer} goes on with {json.dumps(extra)[:300]}"
        if ra["kind"] != rb["kind"]:
            return f"record {i}: A has a {ra['kind']} record at t={ra.get('t')}, B a {rb['kind']} at t={rb.get('t')}"
        keys = [k for k in dict.fromkeys([*ra, *rb]) if ra.get(k) != rb.get(k)]
        lines = [f"record {i} ({ra['kind']}, t={ra.get('t')}): {', '.join(keys)} differ"]
        for k in keys:
            lines.append(f"  {k}: A {json.dumps(ra.get(k))[:400]}")
            lines.append(f"  {k}: B {json.dumps(rb.get(k))[:400]}")
        return "\n".join(lines)
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--variables", action="store_true", help="the monitored variables must be equal too")
    args = parser.parse_args(argv)
    a, b = records(args.a, args.variables), records(args.b, args.variables)
    difference = first_difference(a, b)
    if difference is None:
        print(f"identical: {len(a)} records")
        return 0
    print(difference)
    return 1


if __name__ == "__main__":
    sys.exit(main())
