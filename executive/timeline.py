"""The picture of a run (a ``wrc-run/1`` run log) against time: lanes for the worker's activity, the robot's
active behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value,
the events and the outcome::

    render_run(read_runlog("run.jsonl"), "run.png")     # .png or .svg

Always matplotlib (there is no DOT form of a timeline); the shared drawing helpers are :mod:`executive.picture`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive.picture import CHAR_W, FONT, FONT_SIZE, STATUS_COLOURS, Rendered, short, writable

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from executive.runlog import RunLog, Tick

__all__ = ["TIMELINE_FORMATS", "render_run"]

TIMELINE_FORMATS = ("png", "svg")
"""The formats a timeline can be written in."""


@dataclass(frozen=True)
class _Span:
    start: float
    end: float
    value: Any


def _spans(ticks: Sequence[Tick], end: float, value: Callable[[Tick], Any]) -> list[_Span]:
    """Runs of equal ``value`` over consecutive ticks; a tick lasts until the next one (the last until ``end``)."""
    out: list[_Span] = []
    for i, tick in enumerate(ticks):
        stop = ticks[i + 1].t if i + 1 < len(ticks) else max(end, tick.t)
        v = value(tick)
        if out and out[-1].value == v and abs(out[-1].end - tick.t) < 1e-9:
            out[-1] = _Span(out[-1].start, stop, v)
        else:
            out.append(_Span(tick.t, stop, v))
    return [s for s in out if s.value is not None]


def _waiting(tick: Tick) -> bool:
    if "wait" in tick.statuses:
        return tick.statuses["wait"] == "RUNNING"
    return tick.active is None or tick.decision == "wait"


def _wait_cause(tick: Tick) -> str:
    false_guards = [name for name, value in tick.guards.items() if not value]
    if tick.active is not None and false_guards:
        return f"{tick.active} halted: guard {', '.join(false_guards)} false"
    if tick.decision == "wait" and tick.note:
        return tick.note
    if false_guards and tick.decision != "wait":
        return f"{tick.decision}: guard {', '.join(false_guards)} false"
    if tick.decision == "wait":
        return "decision: wait"
    return tick.feedback or f"{tick.decision} may not run"


def _behaviour_colours(names: Iterable[str]) -> dict[str, str]:
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]
    return {name: palette[i % len(palette)] for i, name in enumerate(dict.fromkeys(names))}


def _run_figure(log: RunLog, title: str | None) -> Figure:
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    ticks = log.ticks
    start = log.start
    step = 1.0 / log.header.tick_hz if log.header.tick_hz else 0.0
    end = max(log.end, (ticks[-1].t + step) if ticks else log.end)
    if end <= start:
        end = start + 1.0
    guards = log.guard_names()
    lanes = ["worker", "robot", "decision", "waiting", *[f"guard: {g}" for g in guards]]
    behaviours = [t.active for t in ticks if t.active] + [t.decision for t in ticks if t.decision != "wait"]
    behaviours += [e.behaviour for e in log.events if e.behaviour]
    colours = _behaviour_colours(behaviours)
    waits = _spans(ticks, end, lambda x: _wait_cause(x) if _waiting(x) else None)
    causes = list(dict.fromkeys(s.value for s in waits))
    cause_palette = ["#f4a261", "#e76f51", "#e9c46a", "#a8dadc", "#cdb4db", "#b5838d", "#adb5bd", "#90be6d"]
    cause_colours = {c: cause_palette[i % len(cause_palette)] for i, c in enumerate(causes)}
    height = 1.5 + 0.55 * len(lanes) + 0.25 * (len(causes) + len(colours)) / 2 + 0.9
    fig_w = 13.0
    left = min(0.35, (max(len(x) for x in lanes) * CHAR_W * 1.1 + 0.35) / fig_w)
    fig = Figure(figsize=(fig_w, height), dpi=110)
    ax = fig.add_axes((left, 0.0, 0.97 - left, 1.0))
    legend_h = 0.25 * ((len(causes) + 1) // 2) + 0.8
    ax.set_position((left, legend_h / height, 0.97 - left, 1 - (legend_h + 0.95) / height))
    ax.set_xlim(start, end + (end - start) * 0.01)
    ax.set_ylim(len(lanes) - 0.4, -0.6)
    ax.set_yticks(range(len(lanes)), lanes, fontsize=FONT_SIZE + 0.5, family=FONT)
    ax.set_xlabel("time (s)", fontsize=FONT_SIZE + 0.5)
    ax.grid(axis="x", color="#dddddd", lw=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    seconds_per_inch = (end - start) / (fig_w * (0.97 - left))

    def bar(lane: int, span: _Span, colour: str, label: str | None = None, hatch: str | None = None,
            alpha: float = 1.0, text_colour: str = "black") -> None:
        ax.barh(lane, span.end - span.start, left=span.start, height=0.6, color=colour, alpha=alpha,
                edgecolor="white" if hatch is None else colour, hatch=hatch, lw=0.5)
        if label and (span.end - span.start) / seconds_per_inch > len(label) * CHAR_W * 1.05:
            ax.text((span.start + span.end) / 2, lane, label, ha="center", va="center", fontsize=FONT_SIZE - 0.5,
                    color=text_colour, family=FONT, clip_on=True)

    worker_spans = _spans(ticks, end, lambda x: x.worker)
    for span in worker_spans:
        bar(0, span, "#c9c9c9", str(span.value))
    if not worker_spans:
        ax.text(start, 0, "  (the run log does not say what the worker did)", va="center", fontsize=FONT_SIZE - 0.5,
                color="#777777", family=FONT)
    for span in _spans(ticks, end, lambda x: (x.active, _waiting(x)) if x.active else None):
        name, waiting = span.value
        bar(1, _Span(span.start, span.end, name), colours[name], name if not waiting else f"{name} (halted)",
            hatch="///" if waiting else None, alpha=0.45 if waiting else 1.0,
            text_colour="black" if waiting else "white")
    for span in _spans(ticks, end, lambda x: x.decision):
        colour = "#d9d9d9" if span.value == "wait" else colours.get(span.value, "#999999")
        bar(2, span, colour, str(span.value), alpha=1.0 if span.value == "wait" else 0.55)
    for span in waits:
        bar(3, span, cause_colours[span.value])
    for i, guard in enumerate(guards):
        for span in _spans(ticks, end, lambda x, g=guard: x.guards.get(g)):
            bar(4 + i, span, STATUS_COLOURS["SUCCESS"] if span.value else STATUS_COLOURS["FAILURE"],
                "true" if span.value else "false")
    marks = {"skill_started": (">", "#333333", 1), "skill_resumed": (">", "#777777", 1),
             "skill_succeeded": ("o", "#2e7d32", 1), "skill_failed": ("X", "#c62828", 1),
             "skill_halted": ("s", "#ef6c00", 1), "guard_false": ("v", "#c62828", 3)}
    shown: dict[str, Any] = {}
    for event in log.events:
        marker, colour, lane = marks.get(event.event, ("d", "#555555", 1))
        handle = ax.scatter([event.t], [lane - 0.38], marker=marker, s=36, color=colour, zorder=5,
                            edgecolors="white", linewidths=0.5)
        shown.setdefault(event.event.replace("_", " "), handle)
    if log.outcome is not None:
        colour = "#2e7d32" if log.outcome.success else "#c62828"
        ax.axvline(log.outcome.t, color=colour, lw=2.0, zorder=6)
        text = ("success" if log.outcome.success else "failure") + (f": {log.outcome.reason}" if log.outcome.reason
                                                                   else "")
        ax.text(log.outcome.t, -0.55, short(text, 70), ha="right" if log.outcome.t > (start + end) / 2 else "left",
                va="top", color=colour, fontsize=FONT_SIZE, fontweight="bold", family=FONT)
    header = log.header
    head = title or " · ".join(x for x in (
        f"run of {header.task}" if header.task else "run",
        f"policy {Path(header.policy).name}" if header.policy else "",
        f"subject {header.extra['subject']}" if "subject" in header.extra else "",
        f"seed {header.extra['seed']}" if "seed" in header.extra else "",
        f"{len(ticks)} ticks") if x)
    fig.text(left, 1 - 0.3 / height, head, fontsize=12, fontweight="bold", va="center", family=FONT)
    handles = [Patch(facecolor=c, label=f"waiting: {short(cause, 60)}") for cause, c in cause_colours.items()]
    if handles:
        fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(left, 0.0), ncol=2, fontsize=FONT_SIZE - 0.5,
                   frameon=False, title="why the robot waited", title_fontsize=FONT_SIZE)
    if shown:
        fig.legend(handles=list(shown.values()), labels=list(shown), loc="upper right",
                   bbox_to_anchor=(0.97, 1 - 0.5 / height), ncol=len(shown), fontsize=FONT_SIZE - 0.5, frameon=False)
    return fig


def render_run(log: RunLog, path: str | Path, *, title: str | None = None) -> Rendered:
    """Draw a run's timeline to ``path`` (.png or .svg): lanes for the worker's activity, the robot's active
    behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value, the
    events and the outcome."""
    target, fmt = writable(path, TIMELINE_FORMATS)
    if not log.ticks:
        raise ValueError(f"{log.path}: the run log has no tick records; nothing to draw")
    _run_figure(log, title).savefig(target, format=fmt)
    return Rendered(target, "matplotlib")
