"""The picture of a run (a ``wrc-run/1`` run log) against time: lanes for the worker's activity, the robot's
active behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value,
the events and the outcome; a log several robots wrote has one lane of those rows per robot (:func:`run_lanes`)::

    render_run(read_runlog("run.jsonl"), "run.png")     # .png or .svg

Always matplotlib (there is no DOT form of a timeline); the shared drawing helpers are :mod:`executive.picture`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
import re
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive.events import EventName
from executive.picture import CHAR_W, FONT, FONT_SIZE, STATUS_COLOURS, Rendered, writable

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from executive.runlog import RunLog, RunOutcome, Tick

__all__ = ["KNOWN_WAITS", "MARKS", "MIN_WIDTH_IN", "TIMELINE_FORMATS", "WAIT_PALETTE", "Lane", "Mark", "outcome_text",
           "render_run", "run_figure", "run_lanes", "wait_colours", "worker_activity"]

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


_STATES = r"s\d+(?:, s\d+)*"
_REWORDED = ((re.compile(rf" \({_STATES} stale\)"), ""), (re.compile(rf": {_STATES}$"), ""),
             (re.compile(r"^(?:wait: )?\S+ just ended; "), "a behaviour just ended; "))
"""What makes one cause of many texts: the state ids a decision note names (``(s16 stale)``, ``: s12, s13``) and the
behaviour that just ended (the active-behaviour row shows which)."""


def _wait_cause(tick: Tick) -> str:
    """Why the robot waited at ``tick``, in words that do not name the behaviour (its row shows which) or the
    states a note lists."""
    false_guards = ", ".join(name for name, value in tick.guards.items() if not value)
    if tick.active is not None and false_guards:
        return f"guard {false_guards} false (halted)"
    if tick.decision == "wait" and tick.note:
        cause = tick.note
    elif false_guards and tick.decision != "wait":
        return f"guard {false_guards} false (not started)"
    elif tick.decision == "wait":
        cause = "decision: wait"
    else:
        cause = tick.feedback or f"{tick.decision} may not run"
    for pattern, replacement in _REWORDED:
        cause = pattern.sub(replacement, cause)
    return cause


KNOWN_WAITS = ("candidates map to different behaviours", "no robot behaviour from the candidates",
               "no learned state matches the observation", "dynamic matching filtered out every static match",
               "dynamic matching skipped", "every candidate is a state where another agent acts",
               "set aside as stale", "a behaviour just ended", "decision: wait", "gave up on")
"""The beginnings of the wait notes (``executive.decision``, ``executive.attempts``, ``executive.leaves``), in the
order their colours are taken from :data:`WAIT_PALETTE`: a known cause has the same colour in every picture."""

WAIT_PALETTE = ("#f3c300", "#e68fac", "#00a6a6", "#a1caf1", "#c2b280", "#8db600", "#882d17", "#604e97", "#f99379",
                "#be0032", "#0067a5", "#f38400", "#875692", "#008856", "#b3446c", "#654522", "#2b3d26", "#e25822",
                "#f6a600", "#dcd300")
"""Twenty clearly distinct colours for the waits, from Kelly's colours of maximum contrast (without white, black
and grey); the first ten keep away from the behaviours' blue, orange, green and purple."""


def wait_colours(causes: Iterable[str]) -> dict[str, str]:
    """A colour per wait cause, no two alike: a known cause (:data:`KNOWN_WAITS`, matched anywhere in the text, so
    a robot's name may come first) takes its fixed place in :data:`WAIT_PALETTE`, the others the unused places in
    order of appearance, and beyond the palette hues spread by the golden angle. Ordered as the legend lists them:
    the known causes in their order, then the others."""
    known: dict[str, int] = {}
    others: list[str] = []
    for cause in dict.fromkeys(causes):
        place = next((i for i, text in enumerate(KNOWN_WAITS) if text in cause), None)
        if place is None:
            others.append(cause)
        else:
            known[cause] = place
    taken = set(known.values())
    free = [i for i in range(len(WAIT_PALETTE)) if i not in taken]
    out = {cause: WAIT_PALETTE[i] for cause, i in sorted(known.items(), key=lambda x: x[1])}
    used = set(out.values())
    for n, cause in enumerate(others):
        colour = WAIT_PALETTE[free[n]] if n < len(free) else _spread(n - len(free), used)
        used.add(colour)
        out[cause] = colour
    return out


def _spread(n: int, used: set[str]) -> str:
    """The ``n``-th colour beyond the palette: hues by the golden angle, light, and none already ``used``."""
    import colorsys

    while True:
        hue = (0.11 + n * 0.618034) % 1.0
        r, g, b = colorsys.hls_to_rgb(hue, 0.62 + 0.12 * (n % 2), 0.65)
        colour = f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"
        if colour not in used:
            return colour
        n += 1


BEHAVIOUR_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
                     "#7f7f7f", "#393b79")
"""The robot behaviours' colours, in order of appearance (matplotlib's tab10, red left for failures)."""


def _behaviour_colours(names: Iterable[str]) -> dict[str, str]:
    return {name: BEHAVIOUR_PALETTE[i % len(BEHAVIOUR_PALETTE)] for i, name in enumerate(dict.fromkeys(names))}


WORKER_PALETTE = ("#c9c9c9", "#e0c9a6", "#b8d8be", "#c6c1e0", "#f0c3b5", "#bfd7ea", "#e6d9a2", "#d9b8cf",
                  "#a9c5c0", "#d5d5a8", "#eeeeee", "#b5a48b")
"""The worker's activities' colours (soft, so the robot's rows stand out), one per kind of activity."""


def worker_activity(text: str) -> str:
    """The kind of a worker's activity: its first word (``walking to gun`` -> ``walking``; ``letting go`` stays
    whole)."""
    words = text.split()
    if not words:
        return text
    return " ".join(words[:2]) if words[0] == "letting" else words[0].rstrip(":")


def outcome_text(outcome: RunOutcome) -> str:
    """How the run ended, for its title: ``success in 43.4 s``, ``failure: timeout at 150 s``; a success's reason
    is added when it says more than ``success`` (``success in 3.5 s: panel installed``)."""
    seconds = f"{outcome.t:.1f}".rstrip("0").rstrip(".") + " s"
    reason = outcome.reason.replace("_", " ") if outcome.reason else ""
    if outcome.success:
        return f"success in {seconds}" + (f": {reason}" if reason and reason != "success" else "")
    return f"failure: {reason or 'unknown reason'} at {seconds}"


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


@dataclass(frozen=True)
class Mark:
    """How an event is drawn: a marker, its colour, whether it is filled, and the row of its robot's lane it is on
    (0: the active behaviour, 2: waiting)."""

    marker: str
    colour: str
    filled: bool = True
    row: int = 0
    size: float = 38.0
    """Area in points squared (a frequent event, the safety layer's speed changes, is drawn small)."""


MARKS: dict[str, Mark] = {
    EventName.SKILL_STARTED: Mark(">", "#333333"), EventName.SKILL_RESUMED: Mark(">", "#1565c0", filled=False),
    EventName.SKILL_SUCCEEDED: Mark("o", "#2e7d32"), EventName.SKILL_FAILED: Mark("X", "#c62828"),
    EventName.SKILL_HALTED: Mark("s", "#ef6c00"), EventName.SKILL_ABANDONED: Mark("x", "#6d4c41"),
    EventName.GUARD_FALSE: Mark("v", "#c62828", row=2), EventName.GAVE_UP: Mark("X", "#b71c1c", row=2),
    EventName.FAULT: Mark("*", "#c62828"), EventName.SAFETY_HOLD: Mark("s", "#ef6c00", filled=False),
    EventName.SAFETY_RESUME: Mark(">", "#ef6c00", filled=False), EventName.SAFETY_ABANDON: Mark("x", "#ef6c00"),
    EventName.SAFETY_SPEED: Mark("|", "#9e9e9e", size=16.0),
    EventName.TAKEOVER: Mark("D", "#6a1b9a"), EventName.HANDBACK: Mark("P", "#6a1b9a")}
"""Event -> how it is drawn; an event not named here is a grey diamond."""

_OTHER_MARK = Mark("d", "#555555")

MIN_WIDTH_IN = 0.05
"""The narrowest a span is drawn, in inches: a grasp of a few ticks stays visible on a 150 s run."""

STAGE_COLOUR = "#455a64"
"""The dashed lines of the stages a task reached (:func:`_draw_stages`)."""

_LANE_IN = 0.5
"""Inches per row of the timeline."""


def _scatter_mark(ax: Any, t: float, y: float, mark: Mark) -> Any:
    if mark.marker in ("|", "x"):
        return ax.scatter([t], [y], marker=mark.marker, s=mark.size, color=mark.colour, zorder=5, linewidths=1.2)
    return ax.scatter([t], [y], marker=mark.marker, s=mark.size, zorder=5,
                      facecolors=mark.colour if mark.filled else "white",
                      edgecolors="white" if mark.filled else mark.colour, linewidths=0.5 if mark.filled else 1.3)


def _legend_label(text: str, width: int) -> str:
    return textwrap.fill(text, width, break_on_hyphens=False)


def run_figure(log: RunLog, title: str | None = None) -> Figure:
    """The figure :func:`render_run` writes: the lanes, the events, the stages and outcome, the title, and under the
    axes a legend each for the robot's behaviours, the worker's activities and the causes of the waits."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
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
    waits = {robot.name: _spans(robot.log.ticks, end, lambda x: _wait_cause(x) if _waiting(x) else None)
             for robot in robots}
    cause_colours = wait_colours(s.value for spans in waits.values() for s in spans)
    fig_w = 13.0
    left = min(0.35, (max(len(x) for x in lanes) * CHAR_W * 1.1 + 0.35) / fig_w)
    right = 0.97
    fig = Figure(figsize=(fig_w, 8.0), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((left, 0.1, right - left, 0.8))
    ax.set_xlim(start, end + (end - start) * 0.01)
    ax.set_ylim(len(lanes) - 0.4, -0.6)
    ax.set_yticks(range(len(lanes)), lanes, fontsize=FONT_SIZE + 0.5, family=FONT)
    ax.set_xlabel("time (s)", fontsize=FONT_SIZE + 0.5)
    ax.grid(axis="x", color="#dddddd", lw=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    seconds_per_inch = (end - start) * 1.01 / (fig_w * (right - left))  # the x limits, as set above
    min_width = MIN_WIDTH_IN * seconds_per_inch

    def bar(lane: int, span: _Span, colour: str, label: str | None = None, hatch: str | None = None,
            alpha: float = 1.0, text_colour: str = "black") -> None:
        ax.barh(lane, max(span.end - span.start, min_width), left=span.start, height=0.6, color=colour,
                alpha=alpha, edgecolor="white" if hatch is None else colour, hatch=hatch, lw=0.5)
        if label and (span.end - span.start) / seconds_per_inch > len(label) * CHAR_W * 1.05:
            ax.text((span.start + span.end) / 2, lane, label, ha="center", va="center", fontsize=FONT_SIZE - 0.5,
                    color=text_colour, family=FONT, clip_on=True)

    activities: dict[str, str] = {}
    if show_worker:
        worker_spans = _spans(ticks, end, lambda x: x.worker)
        kinds = dict.fromkeys(worker_activity(str(span.value)) for span in worker_spans)
        activities = {kind: WORKER_PALETTE[i % len(WORKER_PALETTE)] for i, kind in enumerate(kinds)}
        for span in worker_spans:
            bar(0, span, activities[worker_activity(str(span.value))], str(span.value))
        if not worker_spans:
            ax.text(start, 0, "  (the run log does not say what the worker did)", va="center",
                    fontsize=FONT_SIZE - 0.5, color="#777777", family=FONT)
    shown: dict[str, Any] = {}
    row = 1 if show_worker else 0
    takeovers = False
    for robot in robots:
        if several and row > 0:
            ax.axhline(row - 0.5, color="#999999", lw=0.8)
        takeovers |= _draw_lane(robot, row, end, bar, colours, cause_colours, waits[robot.name])
        for event in robot.log.events:
            mark = MARKS.get(event.event, _OTHER_MARK)
            handle = _scatter_mark(ax, event.t, row + mark.row - 0.38, mark)
            shown.setdefault(event.event.replace("_", " "), handle)
        row += len(robot.rows)
    stage_lines = _draw_stages(ax, log, start, end, seconds_per_inch)
    if log.outcome is not None:
        ax.axvline(log.outcome.t, color="#2e7d32" if log.outcome.success else "#c62828", lw=2.0, zorder=6)
    header = log.header
    head = title or " · ".join(x for x in (
        f"run of {header.task}" if header.task else "run",
        f"policy {Path(header.policy).name}" if header.policy else "",
        f"robots {', '.join(r.name for r in robots)}" if several else "",
        f"subject {header.extra['subject']}" if "subject" in header.extra else "",
        f"seed {header.extra['seed']}" if "seed" in header.extra else "",
        f"{len(ticks)} ticks") if x)
    title_text = fig.text(left, 0.97, head, fontsize=12, fontweight="bold", va="center", family=FONT)
    ended = None
    if log.outcome is not None and title is None:
        ended = fig.text(0, 0.97, "  " + outcome_text(log.outcome), fontsize=12, fontweight="bold", va="center",
                         family=FONT, color="#2e7d32" if log.outcome.success else "#c62828")
    events = fig.legend(handles=list(shown.values()), labels=list(shown), loc="upper right", ncol=min(len(shown), 7),
                        fontsize=FONT_SIZE - 0.5, frameon=False, handletextpad=0.2, columnspacing=1.2,
                        bbox_to_anchor=(right, 0.9)) if shown else None
    # The legends under the axes, one block each, as wide as the axes.
    width_in = fig_w * (right - left)
    blocks = []
    robot_items = [Patch(facecolor=c, label=name) for name, c in colours.items()]
    robot_items.append(Patch(facecolor="#bbbbbb", edgecolor="#888888", hatch="///", alpha=0.6, label="halted"))
    if takeovers:
        robot_items.append(Patch(facecolor="#ce93d8", edgecolor="#ce93d8", hatch="xx", alpha=0.6, label="operator"))
    blocks.append(("robot behaviours (and decisions)", robot_items, min(len(robot_items), 8), None))
    if activities:
        items = [Patch(facecolor=c, label=kind) for kind, c in activities.items()]
        blocks.append(("what the worker did", items, min(len(items), 8), None))
    if cause_colours:
        ncol = 2 if len(cause_colours) > 1 else 1
        chars = int((width_in / ncol - 0.8) / ((FONT_SIZE - 0.5) * 0.56 / 72))
        items = [Patch(facecolor=c, label=_legend_label(cause, chars)) for cause, c in cause_colours.items()]
        blocks.append(("why the robots waited" if several else "why the robot waited", items, ncol, chars))
    legends = [fig.legend(handles=items, loc="upper left", ncol=ncol, fontsize=FONT_SIZE - 0.5, frameon=False,
                          title=name, title_fontsize=FONT_SIZE, alignment="left", handlelength=1.6,
                          columnspacing=1.5, bbox_to_anchor=(left, 0.5)) for name, items, ncol, _ in blocks]
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    heights = [leg.get_window_extent(renderer).height / fig.dpi for leg in legends]
    top_in = 0.5 + (0.35 if events is not None else 0.0) + 0.17 * stage_lines
    axes_in = _LANE_IN * len(lanes) + 0.1
    below_in = 0.55  # the time axis and its label
    total = top_in + axes_in + below_in + sum(heights) + 0.1 * len(heights) + 0.1
    fig.set_size_inches(fig_w, total)
    ax.set_position((left, (total - top_in - axes_in) / total, right - left, axes_in / total))
    title_text.set_y(1 - 0.3 / total)
    if ended is not None:
        ended.set_position((title_text.get_window_extent(renderer).x1 / (fig.dpi * fig_w), 1 - 0.3 / total))
    if events is not None:
        events.set_bbox_to_anchor((right, 1 - 0.5 / total), transform=fig.transFigure)
    y = total - top_in - axes_in - below_in
    for leg, h in zip(legends, heights):
        leg.set_bbox_to_anchor((left * fig_w - 0.1, y), transform=fig.dpi_scale_trans)
        y -= h + 0.1
    return fig


def _draw_stages(ax: Any, log: RunLog, start: float, end: float, seconds_per_inch: float) -> int:
    """The stages the outcome says were reached (``stage_times``: the window task's arrive, pick, install), as dashed
    lines across the timeline, each named above it (a name that would overlap the one before goes a line higher);
    returns how many lines of names there are."""
    times = log.outcome.extra.get("stage_times") if log.outcome is not None else None
    if not isinstance(times, dict):
        return 0
    ends: list[float] = []  # per line of names: where its last name ends, in seconds
    for stage, t in sorted(((k, v) for k, v in times.items() if isinstance(v, (int, float))), key=lambda x: x[1]):
        if not start <= t <= end:
            continue
        label = f"{str(stage).replace('_', ' ')} {t:.1f} s"
        level = next((i for i, e in enumerate(ends) if e < t), len(ends))
        stop = t + (len(label) + 2) * CHAR_W * seconds_per_inch
        ends[level:level + 1] = [stop]
        ax.axvline(t, color=STAGE_COLOUR, lw=1.1, ls=(0, (4, 3)), zorder=4)
        ax.annotate(label, (t, -0.6), xytext=(2, 2 + 12 * level), textcoords="offset points", ha="left",
                    va="bottom", fontsize=FONT_SIZE - 0.5, color=STAGE_COLOUR, family=FONT, fontweight="bold",
                    annotation_clip=False)
    return len(ends)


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
               cause_colours: dict[str, str], waits: list[_Span]) -> bool:
    """One robot's rows from ``row`` down: active behaviour (hatched while halted; an operator's takeover
    cross-hatched), decision, waits, guards; whether an operator took the robot."""
    ticks = robot.log.ticks
    taken = takeover_spans(robot.log.events, end)
    for span in taken:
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
    return bool(taken)


def render_run(log: RunLog, path: str | Path, *, title: str | None = None) -> Rendered:
    """Draw a run's timeline to ``path`` (.png or .svg): lanes for the worker's activity, the robot's active
    behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value, the
    events and the outcome; one lane of the robot's rows per robot in a log several robots wrote."""
    target, fmt = writable(path, TIMELINE_FORMATS)
    if not log.ticks:
        raise ValueError(f"{log.path}: the run log has no tick records; nothing to draw")
    run_figure(log, title).savefig(target, format=fmt)
    return Rendered(target, "matplotlib")
