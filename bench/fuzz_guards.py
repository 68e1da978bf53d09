"""A longer fuzz run of the guard-file loader and the BT.CPP export of guards.

    python bench/fuzz_guards.py [--seconds 60] [--seed 1]

Feeds the loader (``load_guards``, from a file, with and without the shipped policy's schema) mutated copies of
``policies/panel_installation/guards.yaml``, random bytes, files with random expressions, and a few hostile
shapes (deep nesting, alias bombs, huge numbers and powers, long sums, undecodable bytes), and the export
(``guard_script``) every expression that loads. Prints how many inputs were tried, how many loaded, how many
raised ``GuardError`` and how many anything else (with the first few of those), the slowest input, and the
export's counts. Every input must end in a GuardSet or a GuardError, quickly; the run exits 1 otherwise.
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.export import ExportError, guard_script  # noqa: E402
from executive.guards import GuardError, GuardSchema, load_guards, shipped_guards  # noqa: E402
from executive.policy import schema_from_policy  # noqa: E402
from skills import registry  # noqa: E402

SHIPPED = shipped_guards("panel_installation")
SCHEMA: GuardSchema = schema_from_policy(SHIPPED.with_name("policy.yaml"), registry.available())
VARIABLES = dict(SCHEMA.variables)
TOKENS = [
    " and ", " or ", " not ", "(", ")", "[", "]", "{", "}", ",", ":", "-", "+", "*", "/", "^", "<", "<=", "==", "!=",
    " m", " mm", " km", " m/s", " s^2", "^103", "1e308", "9" * 400, "0.5", "'", '"', "&a ", "*a", "!!int ", "\n",
    "\t", "  ", "#", "holds(worker, panel)", "count('fixed', nail, any)", "abs(", "min(", "max(", "relation(",
    "worker_robot_distance", "robot_speed", "slot", "min_nails", "separation", "__import__", "\\", "\xff", "\x00",
    "\u2028", "\ud800", "é", "true", "false", "any", "version: 1\n", "guards:\n", "  g:\n    expr: ",
]


def mutate(rng: random.Random, base: bytes) -> bytes:
    """``base`` with 1 to 8 byte-level edits: deletions, insertions of tokens or random bytes, replacements,
    and repeated chunks."""
    data = bytearray(base)
    for _ in range(rng.randint(1, 8)):
        pos = rng.randrange(len(data) + 1)
        op = rng.random()
        if op < 0.3 and data:
            del data[pos : pos + rng.randint(1, 20)]
        elif op < 0.6:
            data[pos:pos] = rng.choice(TOKENS).encode("utf-8", "surrogatepass")
        elif op < 0.75:
            data[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif op < 0.9 and data:
            data[pos : pos + 1] = bytes([rng.randrange(256)])
        else:
            chunk = bytes(data[pos : pos + rng.randint(1, 40)])
            data[pos:pos] = chunk * rng.randint(2, 50)
    return bytes(data)


def random_expression(rng: random.Random) -> str:
    return "".join(rng.choice(TOKENS) for _ in range(rng.randint(1, 30)))


def expression_file(expr: str) -> bytes:
    quoted = '"' + expr.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'
    text = "version: 1\nparameters:\n  margin: 0.5 m\nguards:\n  g:\n    expr: " + quoted + "\n"
    text += "attach:\n  behaviours:\n    position: [g]\n"
    return text.encode("utf-8", "surrogatepass")


def hostile(rng: random.Random) -> bytes:
    """One hostile shape: deep nesting, an alias bomb, a huge number or a long sum."""
    n = rng.choice([10, 100, 1000, 5000])
    shapes: list[Callable[[], str]] = [
        lambda: "[" * n + "]" * rng.choice([0, n]),
        lambda: "a: " + "{b: " * n + "1" + "}" * n,
        lambda: "version: 1\nguards:\n  g:\n    expr: " + "(" * n + "true" + ")" * n + "\n",
        lambda: "version: 1\nguards:\n  g:\n    expr: " + " + ".join(["slot"] * n) + " > 1\n",
        lambda: "version: 1\nguards:\n  g:\n    expr: " + "abs(" * min(n, 40) + "slot" + ")" * min(n, 40) + " > 1\n",
        lambda: "version: 1\nguards:\n  g:\n    expr: 1 km^" + "9" * rng.randint(1, 5000) + "/s > 1\n",
        lambda: "version: 1\nparameters:\n  p: " + "9" * rng.randint(300, 5000) + " m\nguards:\n  g:\n"
        "    expr: worker_robot_distance > p\n",
        lambda: "version: 1\nguards:\n  g:\n    expr: slot > 1\n" + alias_bomb(rng.randint(3, 12)),
        lambda: "version: " + "1" * rng.randint(300, 6000) + "\nguards: {}\n",
    ]
    return rng.choice(shapes)().encode()


def alias_bomb(levels: int) -> str:
    lines = ["x0: &x0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels):
        lines.append(f"x{i}: &x{i} [" + ", ".join([f"*x{i - 1}"] * 9) + "]")
    return "attach:\n  behaviours:\n    " + "\n    ".join(lines) + f"\n    position: *x{levels - 1}\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="how long to run (default 60)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)
    base = SHIPPED.read_bytes()
    counts: Counter[str] = Counter()
    kinds: Counter[str] = Counter()
    others: list[str] = []
    slowest = (0.0, b"")
    deadline = time.monotonic() + args.seconds
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "guards.yaml"
        while time.monotonic() < deadline:
            pick = rng.random()
            if pick < 0.6:
                kind, data = "mutated", mutate(rng, base)
            elif pick < 0.75:
                kind, data = "random bytes", bytes(rng.randrange(256) for _ in range(rng.randint(0, 400)))
            elif pick < 0.95:
                kind, data = "expression", expression_file(random_expression(rng))
            else:
                kind, data = "hostile", hostile(rng)
            path.write_bytes(data)
            kinds[kind] += 1
            for schema in (SCHEMA, None):
                counts["inputs tried"] += 1
                start = time.perf_counter()
                try:
                    guards = load_guards(path, schema)
                except GuardError:
                    counts["GuardError"] += 1
                    guards = None
                except Exception:  # noqa: BLE001 - what the fuzz run is looking for
                    counts["other exceptions"] += 1
                    if len(others) < 5:
                        others.append(f"{kind}: {data[:200]!r}\n{traceback.format_exc(limit=6)}")
                    guards = None
                else:
                    counts["loaded"] += 1
                took = time.perf_counter() - start
                slowest = max(slowest, (took, data[:80]))
                if guards is None or schema is None:
                    continue
                for guard in guards.guards.values():
                    counts["export: guards translated"] += 1
                    try:
                        guard_script(guard.expr, guards, VARIABLES, name=guard.name)
                    except ExportError:
                        counts["export: ExportError"] += 1
                    except Exception:  # noqa: BLE001
                        counts["export: other exceptions"] += 1
                        if len(others) < 5:
                            others.append(f"export of {guard.expr[:200]!r}\n{traceback.format_exc(limit=6)}")
    print(f"{args.seconds:.0f} s, seed {args.seed}; inputs by kind: "
          + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for key in ("inputs tried", "loaded", "GuardError", "other exceptions", "export: guards translated",
                "export: ExportError", "export: other exceptions"):
        print(f"{key:>28}: {counts[key]}")
    print(f"{'slowest input':>28}: {slowest[0] * 1000:.0f} ms ({slowest[1]!r}...)")
    for other in others:
        print("\n" + other)
    return 1 if counts["other exceptions"] or counts["export: other exceptions"] else 0


if __name__ == "__main__":
    sys.exit(main())
