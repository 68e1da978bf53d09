"""The experiment's plots: ``other`` waiting split into its kinds, and every title and label inside its figure."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from sim.experiment import plots

STALE = "another agent's state, none acting"


def episode(set_name: str, waited: dict[str, float], other: dict[str, float] | None, success: bool = True,
            t: float = 40.0) -> dict[str, Any]:
    summary: dict[str, Any] = {"waited": waited}
    if other is not None:
        summary["waited_other"] = other
    return {"kind": "episode", "set": set_name, "success": success, "sim_time": t, "summary": summary}


def summary_of(records: list[dict[str, Any]], experiment: str = "paper") -> dict[str, Any]:
    sets: dict[str, Any] = {}
    for r in records:
        s = sets.setdefault(r["set"], {"by_strategy": {"two_then_two": {"n": 2, "rate": 0.5, "ci95": [0.1, 0.9]}},
                                       "waited_seconds": {}})
        for k, v in r["summary"]["waited"].items():
            s["waited_seconds"][k] = s["waited_seconds"].get(k, 0.0) + v
    return {"experiment": experiment, "sets": sets}


@pytest.mark.parametrize("records, bars", [
    ([episode("a", {"ambiguous": 2.0, "other": 5.0}, {STALE: 4.0, "no note": 1.0}),
      episode("b", {"other": 3.0}, {STALE: 3.0})],
     {"ambiguous": [2.0, 0.0], f"other: {STALE}": [4.0, 3.0], "other: no note": [1.0, 0.0]}),
    ([episode("a", {"guard": 1.0, "other": 5.0}, None)],  # a record from before the breakdown
     {"guard": [1.0], "other: unexplained": [5.0]}),
    ([episode("a", {"other": 21.0}, {f"kind {i}": float(i) for i in range(1, 7)})],  # 1 + ... + 6 s
     {**{f"other: kind {i}": [float(i)] for i in range(6, 1, -1)}, "other: the rest": [1.0]}),
    ([episode("a", {"no match": 1.5}, None)], {"no match": [1.5]}),
], ids=["split", "unexplained", "the rest", "no other"])
def test_other_waiting_is_split_into_its_kinds(records: list[dict[str, Any]], bars: dict[str, list[float]]) -> None:
    drawn = plots.waiting_bars(summary_of(records), records)
    assert list(drawn) == list(bars)
    for name, values in bars.items():
        assert drawn[name] == pytest.approx(values), name


@pytest.mark.parametrize("experiment, sets", [
    ("smoke", ["demonstrators"]),
    ("paper: twenty demonstrations, twenty policies, the merged policy on 230 new subjects and the window task",
     ["demonstrators (one policy each)", "new subjects, merged policy", "window installation, seed 5"]),
], ids=["short", "long names"])
def test_no_title_or_label_is_cut(tmp_path: Path, experiment: str, sets: list[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    records = [episode(name, {"ambiguous": 3.0, "other": 2.0}, {STALE: 2.0}, t=30.0 + i) for i, name in
               enumerate(sets)]
    figures: list[Any] = []
    real_close = plt.close
    try:
        plt.close = figures.append  # keep each figure to measure it after it is saved
        written = plots.write_plots(tmp_path, summary_of(records, experiment), records)
    finally:
        plt.close = real_close
    assert [p.name for p in written] == ["success.png", "time_to_complete.png", "waiting.png"]
    assert all(p.is_file() for p in written)
    for fig in figures:
        fig.draw_without_rendering()  # lay it out again at the figure's own dpi, then measure
        renderer = fig.canvas.get_renderer()
        box = fig.bbox
        for ax in fig.axes:
            texts = [ax.title, *ax.get_xticklabels(), ax.yaxis.label]
            texts += ax.get_legend().get_texts() if ax.get_legend() else []
            for text in texts:
                if text.get_text():
                    extent = text.get_window_extent(renderer)
                    assert box.x0 - 1 <= extent.x0 and extent.x1 <= box.x1 + 1, text.get_text()
                    assert box.y0 - 1 <= extent.y0 and extent.y1 <= box.y1 + 1, text.get_text()
        real_close(fig)
