"""The handler of ``wrc experiment`` (its options: ``sim.commands.add_experiment``, which registers it)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sim.experiment.config import Config


def experiment_main(args: argparse.Namespace) -> int:
    """Exit 0 when the experiment ran to its end (whatever the success rates), 2 on bad input, 130 on Ctrl-C."""
    from executive.commands import plural
    from sim.experiment.config import load_config
    from sim.experiment.engine import make_engine
    from sim.experiment.results import summarise, table_text, write_results
    from sim.experiment.runner import Progress, Runner, groups_of

    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    config = load_config(args.config)
    if args.check:
        n_eval = sum(len(groups_of(e, ["?"] if e.subjects is not None else [d.id for d in config.demonstrations],
                                   config)) for e in config.evaluations)
        print(f"{config.path}: ok (hash {config.hash}): {plural(len(config.demonstrations), 'demonstration')}, "
              f"{plural(len(config.policy_ids()), 'policy', 'policies')}, "
              f"{plural(len(config.evaluations), 'evaluation set')}, "
              f"{plural(n_eval, 'first-attempt episode')}" + _rounds_line(config))
        return 0
    folder = Path(args.output)
    progress = Progress(None if args.quiet else sys.stderr)
    engine = make_engine(args.engine, jobs=args.jobs, wall_seconds=config.wall_seconds, address=args.address)
    start = time.monotonic()
    runner: Runner | None = None
    try:
        runner = Runner(config, folder, engine, resume=args.resume, progress=progress)
        representative = runner.run()
    except KeyboardInterrupt:
        kept = len(runner.results.records) if runner is not None else 0
        print(f"\ninterrupted: {kept} finished job(s) kept in {folder / 'episodes.jsonl'}; "
              f"continue with: wrc experiment {args.config} -o {folder} --resume", file=sys.stderr)
        return 130
    finally:
        engine.close()
        if runner is not None:
            runner.close()
    elapsed = time.monotonic() - start
    timing = {"jobs": runner.jobs_run, "elapsed": round(elapsed, 1), "engine": args.engine,
              "workers": engine.capacity,
              "jobs_per_minute": round(runner.jobs_run / elapsed * 60, 2) if elapsed > 0 else 0.0}
    records = list(runner.results.records.values())
    summary = summarise(config, records, representative, timing)
    written = write_results(folder, summary, records)
    print(table_text(summary))
    print(f"{runner.jobs_run} job(s) in {elapsed:.0f} s ({timing['jobs_per_minute']:.1f}/min, {engine.capacity} "
          f"worker(s), {args.engine}); wrote {', '.join(str(p) for p in written[:3])} and {len(written) - 3} plots")
    return 0


def _rounds_line(config: Config) -> str:
    """What ``--check`` says of the correction rounds (nothing when the config has none)."""
    from sim.experiment.runner import groups_of

    loop = config.corrections
    if loop is None:
        return ""
    sizes = [len(groups_of(ev, [loop.policy_of(r)], config)) for r, ev in enumerate(loop.rounds)]
    return (f"; {len(sizes)} correction rounds from {loop.policy} ({' + '.join(map(str, sizes))} first-attempt "
            f"episodes, the failures of all but the last run again under the {loop.operator} operator's takeover "
            f"after {loop.takeover_after:g} s stuck)")
