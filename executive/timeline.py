"""The picture of a run (a ``wrc-run/1`` run log) against time: lanes for the worker's activity, the robot's
active behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value,
the events and the outcome; a log several robots wrote has one lane of those rows per robot (:func:`run_lanes`)::

    render_run(read_runlog("run.jsonl"), "run.png")     # .png or .svg

Always matplotlib (there is no DOT form of a timeline); the shared drawing helpers are :mod:`executive.picture`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive.events import EventName
from executive.picture import CHAR_W, FONT, FONT_SIZE, STATUS_COLOURS, Rendered, short, writable

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from executive.runlog import RunLog, Tick

__all__ = ["TIMELINE_FORMATS", "Lane", "render_run", "run_lanes"]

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


@dataclass(frozen=True)
class Lane:
    """One robot's rows of a timeline: its active behaviour, its decision, its waits, each of its guards."""

    name: str
    """The robot's agent id; ``robot`` in a single-robot log."""
    log: RunLog
    """Its part of the run log (the whole log for a single robot)."""
    rows: tuple[str, ...]
    """The rows' labels, top-down."""


def run_lanes(log: RunLog) -> list[Lane]:
    """The lanes of a run's timeline: one per robot of a log several robots wrote (:meth:`RunLog.agents`), its
    rows named after it (``ugv``, ``ugv decision``, ``ugv waiting``, ``ugv guard: G``); one lane ``robot`` with the
    rows ``robot``, ``decision``, ``waiting``, ``guard: G`` for a single-robot log."""
    agents = log.agents()
    if not agents:
        return [Lane("robot", log, ("robot", "decision", "waiting", *[f"guard: {g}" for g in log.guard_names()]))]
    lanes = []
    for agent in agents:
        own = log.of(agent)
        lanes.append(Lane(agent, own, (agent, f"{agent} decision", f"{agent} waiting",
                                       *[f"{agent} guard: {g}" for g in own.guard_names()])))
    return lanes


_MARKS: dict[str, tuple[str, str, int]] = {
    EventName.SKILL_STARTED: (">", "#333333", 0), EventName.SKILL_RESUMED: (">", "#777777", 0),
    EventName.SKILL_SUCCEEDED: ("o", "#2e7d32", 0), EventName.SKILL_FAILED: ("X", "#c62828", 0),
    EventName.SKILL_HALTED: ("s", "#ef6c00", 0), EventName.GUARD_FALSE: ("v", "#c62828", 2),
    EventName.GAVE_UP: ("X", "#b71c1c", 2),
    EventName.TAKEOVER: ("D", "#6a1b9a", 0), EventName.HANDBACK: ("P", "#6a1b9a", 0)}
"""Event -> marker, colour and the row of its robot's lane it is drawn on (0: the active behaviour, 2: waiting)."""


def _run_figure(log: RunLog, title: str | None) -> Figure:
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    ticks = log.ticks
    start = log.start
    step = 1.0 / log.header.tick_hz if log.header.tick_hz else 0.0
    end = max(log.end, (ticks[-1].t + step) if ticks else log.end)
    if end <= start:
        end = start + 1.0
    robots = run_lanes(log)
    several = bool(log.agents())
    show_worker = not several or any(t.worker for t in ticks)
    lanes = (["worker"] if show_worker else []) + [row for robot in robots for row in robot.rows]
    behaviours = [t.active for t in ticks if t.active] + [t.decision for t in ticks if t.decision != "wait"]
    behaviours += [e.behaviour for e in log.events if e.behaviour]
    colours = _behaviour_colours(behaviours)
    waits = {robot.name: _spans(robot.log.ticks, end, lambda x, who=(f"{robot.name}: " if several else ""): (
        who + _wait_cause(x)) if _waiting(x) else None) for robot in robots}
    causes = list(dict.fromkeys(s.value for spans in waits.values() for s in spans))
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

    if show_worker:
        worker_spans = _spans(ticks, end, lambda x: x.worker)
        for span in worker_spans:
            bar(0, span, "#c9c9c9", str(span.value))
        if not worker_spans:
            ax.text(start, 0, "  (the run log does not say what the worker did)", va="center",
                    fontsize=FONT_SIZE - 0.5, color="#777777", family=FONT)
    shown: dict[str, Any] = {}
    row = 1 if show_worker else 0
    for robot in robots:
        if several and row > 0:
            ax.axhline(row - 0.5, color="#999999", lw=0.8)
        _draw_lane(robot, row, end, bar, colours, cause_colours, waits[robot.name])
        for event in robot.log.events:
            marker, colour, offset = _MARKS.get(event.event, ("d", "#555555", 0))
            handle = ax.scatter([event.t], [row + offset - 0.38], marker=marker, s=36, color=colour, zorder=5,
                                edgecolors="white", linewidths=0.5)
            shown.setdefault(event.event.replace("_", " "), handle)
        row += len(robot.rows)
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
        f"robots {', '.join(r.name for r in robots)}" if several else "",
        f"subject {header.extra['subject']}" if "subject" in header.extra else "",
        f"seed {header.extra['seed']}" if "seed" in header.extra else "",
        f"{len(ticks)} ticks") if x)
    fig.text(left, 1 - 0.3 / height, head, fontsize=12, fontweight="bold", va="center", family=FONT)
    handles = [Patch(facecolor=c, label=f"waiting: {short(cause, 60)}") for cause, c in cause_colours.items()]
    if handles:
        fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(left, 0.0), ncol=2, fontsize=FONT_SIZE - 0.5,
                   frameon=False, title="why the robots waited" if several else "why the robot waited",
                   title_fontsize=FONT_SIZE)
    if shown:
        fig.legend(handles=list(shown.values()), labels=list(shown), loc="upper right",
                   bbox_to_anchor=(0.97, 1 - 0.5 / height), ncol=len(shown), fontsize=FONT_SIZE - 0.5, frameon=False)
    return fig


def takeover_spans(events: Sequence[Any], end: float) -> list[_Span]:
    """The spans in which an operator had the robot: from each ``takeover`` event to the next ``handback`` (or
    ``end``); the value is the takeover's detail."""
    spans: list[_Span] = []
    start: tuple[float, str] | None = None
    for event in events:
        if event.event == EventName.TAKEOVER and start is None:
            start = (event.t, event.detail)
        elif event.event == EventName.HANDBACK and start is not None:
            spans.append(_Span(start[0], event.t, start[1]))
            start = None
    if start is not None:
        spans.append(_Span(start[0], end, start[1]))
    return spans


def _draw_lane(robot: Lane, row: int, end: float, bar: Callable[..., None], colours: dict[str, str],
               cause_colours: dict[str, str], waits: list[_Span]) -> None:
    """One robot's rows from ``row`` down: active behaviour (hatched while halted; an operator's takeover
    cross-hatched), decision, waits, guards."""
    ticks = robot.log.ticks
    for span in takeover_spans(robot.log.events, end):
        bar(row, span, "#ce93d8", "operator", hatch="xx", alpha=0.6)
    for span in _spans(ticks, end, lambda x: (x.active, _waiting(x)) if x.active else None):
        name, waiting = span.value
        bar(row, _Span(span.start, span.end, name), colours[name], name if not waiting else f"{name} (halted)",
            hatch="///" if waiting else None, alpha=0.45 if waiting else 1.0,
            text_colour="black" if waiting else "white")
    for span in _spans(ticks, end, lambda x: x.decision):
        colour = "#d9d9d9" if span.value == "wait" else colours.get(span.value, "#999999")
        bar(row + 1, span, colour, str(span.value), alpha=1.0 if span.value == "wait" else 0.55)
    for span in waits:
        bar(row + 2, span, cause_colours[span.value])
    for i, guard in enumerate(robot.log.guard_names()):
        for span in _spans(ticks, end, lambda x, g=guard: x.guards.get(g)):
            bar(row + 3 + i, span, STATUS_COLOURS["SUCCESS"] if span.value else STATUS_COLOURS["FAILURE"],
                "true" if span.value else "false")


def render_run(log: RunLog, path: str | Path, *, title: str | None = None) -> Rendered:
    """Draw a run's timeline to ``path`` (.png or .svg): lanes for the worker's activity, the robot's active
    behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value, the
    events and the outcome; one lane of the robot's rows per robot in a log several robots wrote."""
    target, fmt = writable(path, TIMELINE_FORMATS)
    if not log.ticks:
        raise ValueError(f"{log.path}: the run log has no tick records; nothing to draw")
    _run_figure(log, title).savefig(target, format=fmt)
    return Rendered(target, "matplotlib")
