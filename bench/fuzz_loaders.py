"""A longer fuzz run of every loader: mutated copies of the shipped files and random bytes, counted.

    .venv/bin/python bench/fuzz_loaders.py --seconds 120      # the time is shared out between the loaders
    .venv/bin/python bench/fuzz_loaders.py --loader policy --seconds 30 --seed 7

Per loader it prints how many inputs it tried, how many loaded, how many gave the project's error (naming
``FILE:LINE`` on every problem), how many gave anything else (a bug: the first few are shown), and the slowest
input. The mutations are those of ``tests/test_loaders_fuzz.py`` (bytes, lines, tokens, the data tree, random
bytes and the special inputs: an alias bomb, deep nesting, huge numbers). Exits 1 when any input gave another
exception.
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.test_loaders_fuzz import KINDS, LOADERS, Loader, mutate, run_loader  # noqa: E402


@dataclass
class Tally:
    """The outcomes of one loader's run."""

    counts: Counter[str] = field(default_factory=Counter)
    slowest: tuple[float, str] = (0.0, "")
    others: list[str] = field(default_factory=list)


def fuzz(loader: Loader, seconds: float, rng: random.Random, full: bool) -> Tally:
    """Feed ``loader`` mutated inputs for ``seconds``."""
    if full and loader.lines is not None:
        loader = Loader(loader.name, loader.source, loader.load, loader.error, loader.file_name, loader.json_lines)
    tally = Tally()
    with tempfile.TemporaryDirectory() as folder:
        path = loader.prepare(Path(folder))
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            kind = rng.choice(KINDS)
            data = mutate(loader, kind, rng)
            outcome = run_loader(loader, path, data)
            tally.counts["tried"] += 1
            tally.counts[outcome.result] += 1
            if outcome.seconds > tally.slowest[0]:
                tally.slowest = (outcome.seconds, f"{kind}, {len(data)} bytes: {outcome.detail[:100]}")
            if outcome.result == "other" and len(tally.others) < 5:
                tally.others.append(f"{kind}: {outcome.detail}")
    return tally


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="total time, shared out (default 120)")
    parser.add_argument("--loader", choices=sorted(LOADERS), action="append", help="only these loaders")
    parser.add_argument("--seed", type=int, default=0, help="seed of the mutations (default 0)")
    parser.add_argument("--full", action="store_true", help="fuzz the whole shipped recording (slower inputs)")
    args = parser.parse_args(argv)
    names = args.loader or list(LOADERS)
    rng = random.Random(args.seed)
    print(f"{'loader':24s} {'tried':>7s} {'loaded':>7s} {'errors':>7s} {'other':>6s}  slowest")
    failed = False
    for name in names:
        tally = fuzz(LOADERS[name], args.seconds / len(names), rng, args.full)
        c = tally.counts
        print(f"{name:24s} {c['tried']:7d} {c['loaded']:7d} {c['error']:7d} {c['other']:6d}  "
              f"{tally.slowest[0] * 1000:.0f} ms ({tally.slowest[1]})", flush=True)
        for other in tally.others:
            print(f"    OTHER {other[:400]}")
        failed |= c["other"] > 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
