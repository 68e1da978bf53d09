"""The experiment's plots (matplotlib, Agg): success by set and strategy, time to complete, where the robot waited.

Each figure is laid out by matplotlib's constrained layout and its title wrapped to the figure's width, so no title
or label is cut; the waiting plot splits ``other`` into what those waits were (``summary.waited_other`` of the
episode records, :func:`sim.experiment.classify.other_wait`).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sim.experiment.classify import WAIT_REASONS

DPI = 110
WAIT_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c",
                "#ccb974", "#64b5cd", "#2b3d26", "#f3c300")
"""One colour per stacked bar of the waiting plot, in order (seaborn's deep palette, then two of Kelly's)."""
OTHER_SHOWN = 5
"""How many kinds of ``other`` wait the waiting plot names; the rest are one bar, ``other: the rest``."""


def _title(ax: Any, text: str, width_in: float, fontsize: float = 10.0) -> None:
    """``text`` as the title of ``ax``, wrapped to ``width_in`` inches."""
    chars = max(20, int(width_in / (fontsize * 0.55 / 72)))
    ax.set_title(textwrap.fill(text, chars), fontsize=fontsize)


def _wrap(text: str, chars: int) -> str:
    return textwrap.fill(text, chars, break_long_words=False)


def other_waits(records: Sequence[Mapping[str, Any]], sets: Sequence[str]) -> dict[str, dict[str, float]]:
    """Per set, seconds of ``other`` waiting per kind (:func:`~sim.experiment.classify.other_wait`), summed over
    its episodes; the part of ``other`` no record explains (a record from before the breakdown) is
    ``unexplained``."""
    out: dict[str, dict[str, float]] = {name: {} for name in sets}
    for r in records:
        if r.get("kind") != "episode" or r.get("set") not in out:
            continue
        summary = dict(r.get("summary") or {})
        parts = {str(k): float(v) for k, v in dict(summary.get("waited_other") or {}).items()}
        rest = float(dict(summary.get("waited") or {}).get("other", 0.0)) - math.fsum(parts.values())
        if rest > 0.05:
            parts["unexplained"] = parts.get("unexplained", 0.0) + rest
        into = out[str(r["set"])]
        for kind, seconds in parts.items():
            into[kind] = into.get(kind, 0.0) + seconds
    return out


def waiting_bars(summary: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> dict[str, list[float]]:
    """The stacked bars of the waiting plot, bottom up: each of :data:`WAIT_REASONS` but ``other`` (seconds per
    set), then ``other: KIND`` for the :data:`OTHER_SHOWN` kinds waited longest over all sets, then ``other: the
    rest``; a bar no set has is left out."""
    sets = list(summary["sets"])
    bars = {reason: [float(summary["sets"][s]["waited_seconds"].get(reason, 0.0)) for s in sets]
            for reason in WAIT_REASONS if reason != "other"}
    others = other_waits(records, sets)
    total_other = [float(summary["sets"][s]["waited_seconds"].get("other", 0.0)) for s in sets]
    totals: dict[str, float] = {}
    for per_set in others.values():
        for kind, seconds in per_set.items():
            totals[kind] = totals.get(kind, 0.0) + seconds
    named = sorted(totals, key=lambda k: (-totals[k], k))[:OTHER_SHOWN]
    for kind in named:
        bars[f"other: {kind}"] = [others[s].get(kind, 0.0) for s in sets]
    rest = [max(0.0, total - sum(others[s].get(k, 0.0) for k in named)) for s, total in zip(sets, total_other)]
    bars["other: the rest"] = rest
    return {name: values for name, values in bars.items() if any(v > 0.0 for v in values)}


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
            labels.append(f"{_wrap(name, 16)}\n{strategy}")
            rates.append(rate["rate"])
            lows.append(rate["rate"] - rate["ci95"][0])
            highs.append(rate["ci95"][1] - rate["rate"])
    width = max(4.5, 0.9 * len(labels) + 1.5)
    fig, ax = plt.subplots(figsize=(width, 3.8), layout="constrained")
    ax.bar(range(len(labels)), [100 * r for r in rates], yerr=[[100 * x for x in lows], [100 * x for x in highs]],
           color="#4c72b0", capsize=3)
    ax.set_xticks(range(len(labels)), labels, fontsize=7)
    ax.set_ylim(0, 105)
    ax.set_ylabel("first-attempt success (%)")
    _title(ax, f"{summary['experiment']}: success by set and strategy (95% Wilson)", width - 0.8)
    written.append(folder / "success.png")
    fig.savefig(written[-1], dpi=DPI)
    plt.close(fig)

    # Time to complete (successful episodes), per set.
    data = {name: [float(r["sim_time"]) for r in records if r.get("kind") == "episode" and r.get("set") == name
                   and r.get("success")] for name in sets}
    data = {k: v for k, v in data.items() if v}
    width = max(4.5, 1.2 * len(data) + 1.5)
    fig, ax = plt.subplots(figsize=(width, 3.8), layout="constrained")
    if data:
        ax.boxplot(list(data.values()))
        ax.set_xticks(range(1, len(data) + 1), [_wrap(x, 16) for x in data], fontsize=8)
    ax.set_ylabel("simulated time to complete (s)")
    _title(ax, f"{summary['experiment']}: time to complete (successful episodes)", width - 0.8)
    written.append(folder / "time_to_complete.png")
    fig.savefig(written[-1], dpi=DPI)
    plt.close(fig)

    # Where the robot waited: seconds per reason, stacked per set, ``other`` split into its kinds.
    bars = waiting_bars(summary, records)
    width = max(6.5, 1.2 * len(sets) + 4.5)
    fig, ax = plt.subplots(figsize=(width, 4.0), layout="constrained")
    bottom = [0.0] * len(sets)
    for i, (name, values) in enumerate(bars.items()):
        ax.bar(range(len(sets)), values, bottom=bottom, label=textwrap.fill(name, 42),
               color=WAIT_COLOURS[i % len(WAIT_COLOURS)], edgecolor="white", linewidth=0.5)
        bottom = [b + v for b, v in zip(bottom, values)]
    ax.set_xticks(range(len(sets)), [_wrap(x, 16) for x in sets], fontsize=8)
    ax.set_ylabel("seconds the robot waited (all episodes)")
    _title(ax, f"{summary['experiment']}: where the robot waited", width - 3.5)
    if bars:
        handles, names = ax.get_legend_handles_labels()
        ax.legend(handles[::-1], names[::-1], fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  frameon=False, title="why (top of the bar first)", title_fontsize=7.5)
    written.append(folder / "waiting.png")
    fig.savefig(written[-1], dpi=DPI)
    plt.close(fig)
    return written
