"""The experiment's plots (matplotlib, Agg): success by set and strategy, time to complete, where the robot waited."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sim.experiment.classify import WAIT_REASONS


def write_plots(folder: Path, summary: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> list[Path]:
    """Write ``success.png``, ``time_to_complete.png`` and ``waiting.png`` into ``folder``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sets = summary["sets"]
    written: list[Path] = []

    # Success by set and strategy, with the Wilson intervals as error bars.
    labels, rates, lows, highs = [], [], [], []
    for name, s in sets.items():
        for strategy, rate in s["by_strategy"].items():
            if not rate["n"]:
                continue
            labels.append(f"{name}\n{strategy}")
            rates.append(rate["rate"])
            lows.append(rate["rate"] - rate["ci95"][0])
            highs.append(rate["ci95"][1] - rate["rate"])
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(labels) + 1.5), 3.6))
    ax.bar(range(len(labels)), [100 * r for r in rates], yerr=[[100 * x for x in lows], [100 * x for x in highs]],
           color="#4c72b0", capsize=3)
    ax.set_xticks(range(len(labels)), labels, fontsize=7)
    ax.set_ylim(0, 105)
    ax.set_ylabel("first-attempt success (%)")
    ax.set_title(f"{summary['experiment']}: success by set and strategy (95% Wilson)")
    fig.tight_layout()
    written.append(folder / "success.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # Time to complete (successful episodes), per set.
    data = {name: [float(r["sim_time"]) for r in records if r.get("kind") == "episode" and r.get("set") == name
                   and r.get("success")] for name in sets}
    data = {k: v for k, v in data.items() if v}
    fig, ax = plt.subplots(figsize=(max(4.0, 1.2 * len(data) + 1.5), 3.6))
    if data:
        ax.boxplot(list(data.values()))
        ax.set_xticks(range(1, len(data) + 1), list(data), fontsize=8)
    ax.set_ylabel("simulated time to complete (s)")
    ax.set_title("time to complete (successful episodes)")
    fig.tight_layout()
    written.append(folder / "time_to_complete.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # Where the robot waited: seconds per reason, stacked per set.
    fig, ax = plt.subplots(figsize=(max(4.0, 1.2 * len(sets) + 2.5), 3.6))
    bottom = [0.0] * len(sets)
    for reason in WAIT_REASONS:
        values = [float(s["waited_seconds"].get(reason, 0.0)) for s in sets.values()]
        ax.bar(range(len(sets)), values, bottom=bottom, label=reason)
        bottom = [b + v for b, v in zip(bottom, values)]
    ax.set_xticks(range(len(sets)), list(sets), fontsize=8)
    ax.set_ylabel("seconds the robot waited")
    ax.set_title("where the robot waited")
    ax.legend(fontsize=7)
    fig.tight_layout()
    written.append(folder / "waiting.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written
