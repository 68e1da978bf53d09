"""Pictures: the compiled behaviour tree, the learned ESEC state graph, and a run's timeline.

Every picture comes out on a machine set up by the README alone: Graphviz's ``dot`` draws the tree and the ESEC
graph when it is installed, matplotlib (a dependency) otherwise; the timeline is always matplotlib. The format is
the file's extension: ``.png``, ``.svg`` or ``.dot`` (DOT source, written without Graphviz)::

    render_tree(root, "tree.png", statuses=runlog.tick_at(12.0).statuses)   # colour by status at t = 12 s
    render_esec(model, "esec.svg", guards=guards)
    render_run(runlog, "run.png")

The tree functions are generic over py_trees trees. They read a node's class (Sequence, Selector, Parallel,
Decorator, leaf) and three optional attributes the compiler sets: ``expression`` (a guard's condition),
``skill_name`` and ``goal`` (a skill leaf's skill and its parameters). A node whose ``expression`` is a string is
drawn as a guard with its condition; a node with a ``skill_name`` as a skill.

Matplotlib is used through :class:`matplotlib.figure.Figure` only (no pyplot, no global backend switch).
"""

from __future__ import annotations

import shutil
import subprocess
import textwrap
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import py_trees

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from executive.esec import ESECModel
    from executive.guards import GuardSet
    from executive.runlog import RunLog, Tick

FORMATS = ("png", "svg", "dot")
RENDERERS = ("auto", "graphviz", "matplotlib")

STATUS_COLOURS: Mapping[str, str] = {
    "RUNNING": "#f9d56e",
    "SUCCESS": "#8fd694",
    "FAILURE": "#f28b82",
    "INVALID": "#e6e6e6",
}
"""Fill colour per py_trees status; INVALID is a node not ticked at that time."""
KIND_COLOURS: Mapping[str, str] = {
    "sequence": "#fbd9b0",
    "selector": "#c7ecf2",
    "parallel": "#f7eeb0",
    "composite": "#fbd9b0",
    "guard": "#fff6d5",
    "decorator": "#f4f4f8",
    "skill": "#d4e6f7",
    "condition": "#eeeeee",
    "action": "#e4e4e4",
}
"""Fill colour per kind of node when no statuses are shown (after py_trees.display: sequences orange, selectors
cyan, decorators white, leaves grey; skills blue and guards yellow added)."""
_SYMBOLS = {"sequence": "→ ", "selector": "? ", "parallel": "⇉ ", "composite": ""}
_DOT_SHAPES = {"sequence": "box", "selector": "octagon", "parallel": "parallelogram", "composite": "box",
               "guard": "hexagon", "decorator": "ellipse", "skill": "box", "condition": "ellipse", "action": "ellipse"}
ROBOT_COLOUR = "#1565c0"
WORKER_COLOUR = "#8a8a8a"
_FONT = "DejaVu Sans"


def has_graphviz() -> bool:
    """Whether Graphviz's ``dot`` is on the PATH."""
    return shutil.which("dot") is not None


def picture_format(path: str | Path, allowed: Sequence[str] = FORMATS) -> str:
    """The format named by the file's extension; ``ValueError`` naming the allowed ones otherwise."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in allowed:
        shown = ", ".join(f".{a}" for a in allowed)
        found = f"'.{suffix}'" if suffix else "no extension"
        raise ValueError(f"cannot tell the picture format of {path}: expected a file name ending in {shown}, "
                         f"found {found}")
    return suffix


@dataclass(frozen=True)
class Rendered:
    """A picture written: where, and by what (``graphviz``, ``matplotlib`` or ``dot-source``)."""

    path: Path
    renderer: str


# ------------------------------------------------------------------------------------------------- the tree


@dataclass
class NodeView:
    """One tree node as drawn: its name, its kind, extra label lines, its status (or None) and its children."""

    name: str
    kind: str
    detail: list[str]
    status: str | None
    children: list[NodeView] = field(default_factory=list)

    def walk(self) -> Iterable[NodeView]:
        yield self
        for child in self.children:
            yield from child.walk()


def _pretty_expression(text: str) -> str:
    """Whitespace collapsed, one redundant pair of outer parentheses removed."""
    text = " ".join(text.split())
    if text.startswith("(") and text.endswith(")"):
        depth = 0
        for i, char in enumerate(text):
            depth += char == "("
            depth -= char == ")"
            if depth == 0 and i < len(text) - 1:
                return text
        return text[1:-1].strip()
    return text


def _short(value: Any, width: int = 24) -> str:
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def node_kind(node: py_trees.behaviour.Behaviour) -> str:
    """sequence, selector, parallel, composite, guard, decorator, skill, condition or action."""
    if isinstance(getattr(node, "expression", None), str):
        return "guard"
    if isinstance(node, py_trees.composites.Selector):
        return "selector"
    if isinstance(node, py_trees.composites.Sequence):
        return "sequence"
    if isinstance(node, py_trees.composites.Parallel):
        return "parallel"
    if isinstance(node, py_trees.composites.Composite):
        return "composite"
    if isinstance(node, py_trees.decorators.Decorator):
        return "decorator"
    if getattr(node, "skill_name", None) is not None:
        return "skill"
    name = node.name
    if type(node).__name__.endswith("Condition") or name.endswith("?") or ": " in name:
        return "condition"
    return "action"


def tree_view(root: py_trees.behaviour.Behaviour, statuses: Mapping[str, str] | None = None,
              wrap: int = 34) -> NodeView:
    """The drawable view of a py_trees tree. With ``statuses`` (node name → status) every node gets one; a node
    not named there is INVALID (not ticked)."""

    def view(node: py_trees.behaviour.Behaviour) -> NodeView:
        kind = node_kind(node)
        detail: list[str] = []
        if kind == "guard":
            detail = textwrap.wrap(_pretty_expression(node.expression), wrap) or [""]  # type: ignore[attr-defined]
        elif kind == "skill":
            skill = str(getattr(node, "skill_name"))
            if skill != node.name:
                detail.append(f"skill: {skill}")
            goal = getattr(node, "goal", None)
            if isinstance(goal, Mapping):
                detail += [f"{k} = {_short(v)}" for k, v in list(goal.items())[:4]]
            elif goal is not None:
                detail.append(f"goal: {_short(goal)}")
        elif kind == "decorator":
            detail.append(type(node).__name__)
        elif kind in ("sequence", "selector") and getattr(node, "memory", False):
            detail.append("(with memory)")
        status = None if statuses is None else statuses.get(node.name, "INVALID")
        return NodeView(node.name, kind, detail, status, [view(c) for c in node.children])

    return view(root)


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def tree_dot(root: py_trees.behaviour.Behaviour, statuses: Mapping[str, str] | None = None,
             title: str | None = None) -> str:
    """DOT source of the tree: shapes after py_trees.display (sequence box, selector octagon, decorator ellipse),
    guards as hexagons labelled with their condition, skills as boxes with their goal; filled by status when
    ``statuses`` are given, by kind otherwise."""
    top = tree_view(root, statuses)
    lines = ["digraph tree {",
             '  graph [ordering=out, rankdir=TB, nodesep=0.25, ranksep=0.45, fontname="Helvetica", fontsize=12'
             + (f", label={_dot_quote(title)}, labelloc=t" if title else "") + "];",
             '  node [fontname="Helvetica", fontsize=10, style="filled", penwidth=1.2];',
             '  edge [color="#666666", arrowsize=0.6];']
    ids: dict[int, str] = {}
    for i, node in enumerate(top.walk()):
        ids[id(node)] = f"n{i}"
        label = _SYMBOLS.get(node.kind, "") + node.name
        if node.detail:
            label += "\n" + "\n".join(node.detail)
        if node.status is not None:
            label += f"\n[{node.status}]"
            fill = STATUS_COLOURS.get(node.status, "#ffffff")
        else:
            fill = KIND_COLOURS[node.kind]
        style = '"filled,rounded"' if node.kind in ("skill", "sequence", "composite") else "filled"
        pen = ', penwidth=2.2, color="#b8860b"' if node.kind == "guard" else ""
        lines.append(f"  n{i} [label={_dot_quote(label)}, shape={_DOT_SHAPES[node.kind]}, style={style}, "
                     f'fillcolor="{fill}"{pen}];')
    for node in top.walk():
        for child in node.children:
            lines.append(f"  {ids[id(node)]} -> {ids[id(child)]};")
    lines.append("}")
    return "\n".join(lines) + "\n"


# Box geometry for the matplotlib drawings, in inches (the axes span the figure 1:1, so a data unit is an inch).
_FONT_SIZE = 9.0
_CHAR_W = _FONT_SIZE * 0.62 / 72
_LINE_H = _FONT_SIZE * 1.45 / 72
_PAD = 0.12


def _box_size(lines: Sequence[str]) -> tuple[float, float]:
    width = max((len(x) for x in lines), default=1) * _CHAR_W + 2 * _PAD
    return max(width, 0.7), len(lines) * _LINE_H + 2 * _PAD


def _new_figure(width: float, height: float) -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.axis("off")
    return fig, ax


def _draw_box(ax: Axes, x: float, y: float, w: float, h: float, title: str, body: Sequence[str], fill: str,
              edge: str = "#444444", lw: float = 1.0, style: str = "round,pad=0,rounding_size=0.08",
              linestyle: str = "-") -> None:
    from matplotlib.patches import FancyBboxPatch

    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle=style, facecolor=fill, edgecolor=edge,
                                linewidth=lw, linestyle=linestyle, zorder=2))
    top = y - h / 2 + _PAD
    ax.text(x, top, title, ha="center", va="top", fontsize=_FONT_SIZE, fontweight="bold", family=_FONT, zorder=3)
    if body:
        ax.text(x, top + _LINE_H, "\n".join(body), ha="center", va="top", fontsize=_FONT_SIZE - 0.5,
                family=_FONT, zorder=3, linespacing=1.3)


def _legend(ax: Axes, x: float, y: float, items: Sequence[tuple[str, str]], title: str) -> None:
    from matplotlib.patches import Rectangle

    ax.text(x, y, title, fontsize=_FONT_SIZE, fontweight="bold", va="center", family=_FONT)
    cursor = x + len(title) * _CHAR_W + 0.2
    for label, colour in items:
        ax.add_patch(Rectangle((cursor, y - 0.08), 0.25, 0.16, facecolor=colour, edgecolor="#444444", lw=0.8))
        ax.text(cursor + 0.32, y, label, fontsize=_FONT_SIZE - 0.5, va="center", family=_FONT)
        cursor += 0.32 + len(label) * _CHAR_W + 0.3


def _tree_figure(top: NodeView, title: str | None) -> Figure:
    """A top-down tidy layout: each subtree as wide as its box or its children side by side, parents centred."""
    hgap, vgap, margin = 0.18, 0.45, 0.3
    sizes: dict[int, tuple[float, float]] = {}
    depth_h: dict[int, float] = {}
    widths: dict[int, float] = {}

    def label_lines(node: NodeView) -> tuple[str, list[str]]:
        body = list(node.detail) + ([f"[{node.status}]"] if node.status else [])
        return _SYMBOLS.get(node.kind, "") + node.name, body

    def measure(node: NodeView, depth: int) -> float:
        title_line, body = label_lines(node)
        w, h = _box_size([title_line + "  ", *body])
        sizes[id(node)] = (w, h)
        depth_h[depth] = max(depth_h.get(depth, 0.0), h)
        kids = sum(measure(c, depth + 1) for c in node.children) + hgap * max(len(node.children) - 1, 0)
        widths[id(node)] = max(w, kids)
        return widths[id(node)]

    total_w = measure(top, 0)
    header = 0.55 if title else 0.0
    legend_h = 0.45
    level_y: dict[int, float] = {}
    y = margin + header
    for depth in sorted(depth_h):
        level_y[depth] = y + depth_h[depth] / 2
        y += depth_h[depth] + vgap
    fig_w = max(total_w + 2 * margin, 6.0)
    fig_h = y - vgap + margin + legend_h
    fig, ax = _new_figure(fig_w, fig_h)
    centres: dict[int, tuple[float, float]] = {}

    def place(node: NodeView, left: float, depth: int) -> None:
        span = widths[id(node)]
        kids = sum(widths[id(c)] for c in node.children) + hgap * max(len(node.children) - 1, 0)
        cursor = left + (span - kids) / 2
        for child in node.children:
            place(child, cursor, depth + 1)
            cursor += widths[id(child)] + hgap
        x = left + span / 2
        if node.children:  # over the middle of its first and last child, kept inside its own span
            x = (centres[id(node.children[0])][0] + centres[id(node.children[-1])][0]) / 2
            half = sizes[id(node)][0] / 2
            x = min(max(x, left + half), left + span - half)
        centres[id(node)] = (x, level_y[depth])

    place(top, margin + (fig_w - 2 * margin - total_w) / 2, 0)
    for node in top.walk():
        x, y0 = centres[id(node)]
        h = sizes[id(node)][1]
        for child in node.children:
            cx, cy = centres[id(child)]
            ax.plot([x, cx], [y0 + h / 2, cy - sizes[id(child)][1] / 2], color="#777777", lw=1.0, zorder=1)
    for node in top.walk():
        x, y0 = centres[id(node)]
        w, h = sizes[id(node)]
        title_line, body = label_lines(node)
        fill = STATUS_COLOURS.get(node.status, "#ffffff") if node.status else KIND_COLOURS[node.kind]
        if node.kind == "guard":
            _draw_box(ax, x, y0, w, h, title_line, body, fill, edge="#b8860b", lw=2.0,
                      style="round4,pad=0,rounding_size=0.15")
        elif node.kind in ("condition", "action", "decorator"):
            _draw_box(ax, x, y0, w, h, title_line, body, fill, style="round,pad=0,rounding_size=0.2")
        else:
            _draw_box(ax, x, y0, w, h, title_line, body, fill, lw=1.4 if node.kind == "skill" else 1.0)
    if title:
        ax.text(fig_w / 2, margin + 0.15, title, ha="center", va="center", fontsize=12, fontweight="bold",
                family=_FONT)
    if any(n.status for n in top.walk()):
        _legend(ax, margin, fig_h - legend_h / 2 - 0.05, [(s.lower(), c) for s, c in STATUS_COLOURS.items()],
                "status:")
    else:
        kinds = [("sequence →", KIND_COLOURS["sequence"]), ("selector ?", KIND_COLOURS["selector"]),
                 ("guard", KIND_COLOURS["guard"]), ("skill", KIND_COLOURS["skill"]),
                 ("condition / action", KIND_COLOURS["action"])]
        _legend(ax, margin, fig_h - legend_h / 2 - 0.05, kinds, "nodes:")
    return fig


def _run_dot(source: str, path: Path, fmt: str, engine: str = "dot") -> bool:
    """Render DOT source with Graphviz; False (and no file) when it is missing or fails."""
    exe = shutil.which(engine)
    if exe is None:
        return False
    result = subprocess.run([exe, f"-T{fmt}", "-o", str(path)], input=source.encode("utf-8"),
                            capture_output=True, check=False, timeout=60)
    return result.returncode == 0 and path.is_file() and path.stat().st_size > 0


def _write(path: str | Path, dot_source: Callable[[], str], figure: Callable[[], Figure],
           renderer: str, engine: str = "dot") -> Rendered:
    if renderer not in RENDERERS:
        raise ValueError(f"unknown renderer {renderer!r}; expected one of {', '.join(RENDERERS)}")
    target = Path(path)
    fmt = picture_format(target)
    if not target.parent.is_dir():
        raise FileNotFoundError(f"cannot write {target}: no directory {target.parent}")
    if fmt == "dot":
        target.write_text(dot_source(), encoding="utf-8")
        return Rendered(target, "dot-source")
    if renderer == "graphviz" and not has_graphviz():
        raise FileNotFoundError("Graphviz's 'dot' is not installed (apt-get install graphviz); "
                                "use --renderer matplotlib or auto")
    if renderer in ("auto", "graphviz") and has_graphviz() and _run_dot(dot_source(), target, fmt, engine):
        return Rendered(target, "graphviz")
    fig = figure()
    fig.savefig(target, format=fmt)
    return Rendered(target, "matplotlib")


def render_tree(root: py_trees.behaviour.Behaviour, path: str | Path, *,
                statuses: Mapping[str, str] | None = None, title: str | None = None,
                renderer: str = "auto") -> Rendered:
    """Draw a py_trees tree to ``path`` (.png, .svg or .dot), coloured by ``statuses`` (node name → status) when
    given. ``renderer``: ``auto`` (Graphviz when installed, matplotlib otherwise), ``graphviz`` or ``matplotlib``."""
    return _write(path, lambda: tree_dot(root, statuses, title),
                  lambda: _tree_figure(tree_view(root, statuses), title), renderer)


# ----------------------------------------------------------------------------------------- the ESEC graph


def _relation_text(relation: Sequence[str]) -> str:
    rtype, a, b = relation
    return f"{rtype}({a}, {b})"


def _compress_ids(ids: Sequence[str]) -> str:
    """``nail_0, nail_1, nail_2, panel_1`` → ``nail_0..2, panel_1`` (runs of consecutive numeric suffixes)."""
    parsed: dict[str, list[int]] = {}
    plain: list[str] = []
    for entity in ids:
        stem, _, number = entity.rpartition("_")
        if stem and number.isdigit():
            parsed.setdefault(stem, []).append(int(number))
        else:
            plain.append(entity)
    parts = list(plain)
    for stem, numbers in parsed.items():
        numbers.sort()
        start = prev = numbers[0]
        for n in [*numbers[1:], None]:
            if n is not None and n == prev + 1:
                prev = n
                continue
            parts.append(f"{stem}_{start}" if start == prev else f"{stem}_{start}..{prev}")
            if n is not None:
                start = prev = n
    return ", ".join(sorted(parts))


def relation_summary(relations: Iterable[Sequence[str]]) -> list[str]:
    """Relations as short lines, those of one type to one entity merged: ``fixed(nail_0..3, panel_0)``,
    ``contact({nail_0..3, panel_0}, wall)``."""
    groups: dict[tuple[str, str], list[str]] = {}
    for rtype, a, b in sorted(relations):
        groups.setdefault((rtype, b), []).append(a)
    lines = []
    for (rtype, b), firsts in sorted(groups.items()):
        text = _compress_ids(firsts)
        lines.append(f"{rtype}({{{text}}}, {b})" if "," in text else f"{rtype}({text}, {b})")
    return lines


@dataclass
class _StateBox:
    id: str
    title: str
    body: list[str]
    robot: bool
    initial: bool
    final: bool
    x: float = 0.0
    y: float = 0.0
    w: float = 0.0
    h: float = 0.0


def _esec_layout(model: ESECModel, per_row: int | None = None) -> tuple[dict[str, _StateBox], list[str], float, float]:
    """States in layers by their depth from the initial state, the layers laid out left to right in rows that
    snake (left to right, then right to left), so a long chain reads like text and every edge stays short. States
    of one layer stack in their slot. Returns the boxes, the relations common to every state, and the size."""
    states = list(model.states)
    common = set.intersection(*(set(model.states[s].graph.relations) for s in states)) if states else set()
    depth: dict[str, int] = {model.initial: 0} if model.initial in model.states else {}
    frontier = list(depth)
    while frontier:
        nxt = []
        for sid in frontier:
            for t in model.transitions_from(sid):
                if t.target not in depth:
                    depth[t.target] = depth[sid] + 1
                    nxt.append(t.target)
        frontier = nxt
    for sid in states:  # unreachable states go after the rest, in file order
        if sid not in depth:
            depth[sid] = max(depth.values(), default=-1) + 1
    layers: dict[int, list[str]] = {}
    for sid in states:
        layers.setdefault(depth[sid], []).append(sid)
    boxes: dict[str, _StateBox] = {}
    for sid in states:
        state = model.states[sid]
        rels = sorted(set(state.graph.relations) - common)
        tags = [tag for tag, on in (("initial", sid == model.initial), ("final", sid == model.final)) if on]
        title = sid + (f"  ({', '.join(tags)})" if tags else "") + f"  t={state.provenance.t:g} s"
        body = relation_summary(rels) or ["(only the common relations)"]
        box = _StateBox(sid, title, body, bool(model.robot_transitions_from(sid)), sid == model.initial,
                        sid == model.final)
        box.w, box.h = _box_size([title, *body])
        boxes[sid] = box
    n_layers = len(layers)
    if per_row is None:
        per_row = n_layers if n_layers <= 6 else min(6, max(4, round((n_layers * 1.3) ** 0.5)))
    slot_w = max((b.w for b in boxes.values()), default=1.0) + 0.9
    rows = [sorted(layers)[i: i + per_row] for i in range(0, n_layers, per_row)]
    margin, row_gap, header = 0.4, 0.75, 0.7
    y = margin + header
    for r, row in enumerate(rows):
        row_h = max(sum(boxes[s].h for s in layers[d]) + 0.25 * (len(layers[d]) - 1) for d in row)
        for i, d in enumerate(row):
            col = i if r % 2 == 0 else per_row - 1 - i
            x = margin + col * slot_w + slot_w / 2
            stack_h = sum(boxes[s].h for s in layers[d]) + 0.25 * (len(layers[d]) - 1)
            cursor = y + (row_h - stack_h) / 2
            for sid in layers[d]:
                boxes[sid].x, boxes[sid].y = x, cursor + boxes[sid].h / 2
                cursor += boxes[sid].h + 0.25
        y += row_h + row_gap
    width = 2 * margin + slot_w * min(per_row, max(n_layers, 1))
    return boxes, relation_summary(common), width, y - row_gap + margin


def _transition_label(model: ESECModel, transition: Any, guards: GuardSet | None) -> str:
    if transition.is_robot:
        label = str(transition.behaviour)
        if guards is not None:
            names = guards.attached(behaviour=transition.behaviour, transition=transition.id)
            if names:
                label += f"\n[{', '.join(names)}]"
        return label
    src, dst = model.states[transition.source].graph.relations, model.states[transition.target].graph.relations
    change = [f"+{_relation_text(r)}" for r in sorted(dst - src)] + [f"−{_relation_text(r)}" for r in sorted(src - dst)]
    return "\n".join(change[:3] + (["…"] if len(change) > 3 else [])) or "(no change)"


def esec_dot(model: ESECModel, guards: GuardSet | None = None) -> str:
    """DOT source of the ESEC graph, with the snake layout pinned (``layout=neato``; ``dot -Tpng`` honours it):
    states as boxes listing their relations (those common to every state in the graph's label), robot transitions
    bold blue labelled with the behaviour (and its guards), the other agents' grey labelled with the change."""
    boxes, common, _, height = _esec_layout(model)
    caption = f"ESEC model {model.name} (task {model.task}): {len(model.states)} states, " \
              f"{len(model.transitions)} transitions, {len(model.robot_transitions)} by the robot"
    if common:
        caption += "\nin every state: " + ", ".join(common)
    lines = ["digraph esec {",
             f'  graph [layout=neato, splines=true, overlap=true, fontname="Helvetica", fontsize=12, '
             f"label={_dot_quote(caption)}, labelloc=t];",
             '  node [shape=box, style="rounded,filled", fontname="Helvetica", fontsize=9];',
             '  edge [fontname="Helvetica", fontsize=9];']
    for box in boxes.values():
        label = _dot_quote(box.title)[1:-1] + "\\n" + "".join(_dot_quote(b)[1:-1] + "\\l" for b in box.body)
        fill = "#d4e6f7" if box.robot else "#f5f5f5"
        pen = 2.4 if box.initial or box.final else 1.0
        lines.append(f'  "{box.id}" [label="{label}", pos="{box.x:.2f},{height - box.y:.2f}!", '
                     f'fillcolor="{fill}", penwidth={pen}];')
    for t in model.transitions:
        text = _dot_quote(_transition_label(model, t, guards))
        if t.is_robot:
            lines.append(f'  "{t.source}" -> "{t.target}" [label={text}, color="{ROBOT_COLOUR}", '
                         f'fontcolor="{ROBOT_COLOUR}", penwidth=2.6];')
        else:
            lines.append(f'  "{t.source}" -> "{t.target}" [label={text}, color="{WORKER_COLOUR}", '
                         f'fontcolor="#555555", style=dashed];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def _esec_figure(model: ESECModel, guards: GuardSet | None) -> Figure:
    from matplotlib.patches import FancyArrowPatch

    boxes, common, width, height = _esec_layout(model)
    foot = 0.35 + 0.2 * len(textwrap.wrap(", ".join(common), int(max(width - 1, 4) / _CHAR_W))) if common else 0.3
    fig, ax = _new_figure(max(width, 7.0), height + foot + 0.3)
    ax.text(0.4, 0.45, f"ESEC model {model.name}  (task {model.task}):  {len(model.states)} states, "
            f"{len(model.transitions)} transitions, {len(model.robot_transitions)} by the robot",
            fontsize=12, fontweight="bold", va="center", family=_FONT)
    for t in model.transitions:
        a, b = boxes[t.source], boxes[t.target]
        robot = t.is_robot
        same_row = abs(a.y - b.y) < 1e-6
        back = same_row and (b.x - a.x) * (1 if a.x <= b.x else -1) < 0
        arrow = FancyArrowPatch((a.x, a.y), (b.x, b.y), arrowstyle="-|>", mutation_scale=14,
                                connectionstyle=f"arc3,rad={0.25 if back else 0.0}",
                                patchA=None, patchB=None, shrinkA=0, shrinkB=0,
                                color=ROBOT_COLOUR if robot else WORKER_COLOUR, lw=2.6 if robot else 1.2,
                                linestyle="-" if robot else (0, (4, 2)), zorder=1)
        # shrink the arrow to the box borders: clip at the boxes' half sizes along the segment
        dx, dy = b.x - a.x, b.y - a.y
        length = max((dx * dx + dy * dy) ** 0.5, 1e-9)

        def clip(box: _StateBox) -> float:
            tx = (box.w / 2) / abs(dx / length) if dx else float("inf")
            ty = (box.h / 2) / abs(dy / length) if dy else float("inf")
            return min(tx, ty) + 0.04

        start = (a.x + dx / length * clip(a), a.y + dy / length * clip(a))
        end = (b.x - dx / length * clip(b), b.y - dy / length * clip(b))
        arrow.set_positions(start, end)
        ax.add_patch(arrow)
        label = _transition_label(model, t, guards)
        mx, my = (start[0] + end[0]) / 2, (start[1] + end[1]) / 2
        ax.text(mx, my - (0.14 if same_row else 0), label, ha="center", va="bottom" if same_row else "center",
                fontsize=_FONT_SIZE if robot else _FONT_SIZE - 1.5, family=_FONT,
                fontweight="bold" if robot else "normal", color=ROBOT_COLOUR if robot else "#555555", zorder=4,
                bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    for box in boxes.values():
        _draw_box(ax, box.x, box.y, box.w, box.h, box.title, box.body, "#d4e6f7" if box.robot else "#f5f5f5",
                  lw=2.4 if box.initial or box.final else 1.0)
    y = height + 0.15
    _legend(ax, 0.4, y, [("state where the robot acts", "#d4e6f7"), ("state where another agent acts", "#f5f5f5")],
            "states:")
    ax.plot([width * 0.62, width * 0.62 + 0.4], [y, y], color=ROBOT_COLOUR, lw=2.6)
    ax.text(width * 0.62 + 0.5, y, "robot behaviour", va="center", fontsize=_FONT_SIZE - 0.5, family=_FONT)
    ax.plot([width * 0.62 + 1.9, width * 0.62 + 2.3], [y, y], color=WORKER_COLOUR, lw=1.2, linestyle=(0, (4, 2)))
    ax.text(width * 0.62 + 2.4, y, "other agent (change)", va="center", fontsize=_FONT_SIZE - 0.5, family=_FONT)
    if common:
        wrapped = textwrap.wrap("In every state: " + ", ".join(common), int(max(width - 1, 4) / _CHAR_W))
        ax.text(0.4, y + 0.3, "\n".join(wrapped), va="top", fontsize=_FONT_SIZE - 0.5, family=_FONT,
                color="#444444")
    return fig


def render_esec(model: ESECModel, path: str | Path, *, guards: GuardSet | None = None,
                renderer: str = "auto") -> Rendered:
    """Draw an ESEC model's state graph to ``path`` (.png, .svg or .dot)."""
    return _write(path, lambda: esec_dot(model, guards), lambda: _esec_figure(model, guards), renderer)


# ------------------------------------------------------------------------------------------ the timeline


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
    left = min(0.35, (max(len(x) for x in lanes) * _CHAR_W * 1.1 + 0.35) / fig_w)
    fig = Figure(figsize=(fig_w, height), dpi=110)
    ax = fig.add_axes((left, 0.0, 0.97 - left, 1.0))
    legend_h = 0.25 * ((len(causes) + 1) // 2) + 0.8
    ax.set_position((left, legend_h / height, 0.97 - left, 1 - (legend_h + 0.95) / height))
    ax.set_xlim(start, end + (end - start) * 0.01)
    ax.set_ylim(len(lanes) - 0.4, -0.6)
    ax.set_yticks(range(len(lanes)), lanes, fontsize=_FONT_SIZE + 0.5, family=_FONT)
    ax.set_xlabel("time (s)", fontsize=_FONT_SIZE + 0.5)
    ax.grid(axis="x", color="#dddddd", lw=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    seconds_per_inch = (end - start) / (fig_w * (0.97 - left))

    def bar(lane: int, span: _Span, colour: str, label: str | None = None, hatch: str | None = None,
            alpha: float = 1.0, text_colour: str = "black") -> None:
        ax.barh(lane, span.end - span.start, left=span.start, height=0.6, color=colour, alpha=alpha,
                edgecolor="white" if hatch is None else colour, hatch=hatch, lw=0.5)
        if label and (span.end - span.start) / seconds_per_inch > len(label) * _CHAR_W * 1.05:
            ax.text((span.start + span.end) / 2, lane, label, ha="center", va="center", fontsize=_FONT_SIZE - 0.5,
                    color=text_colour, family=_FONT, clip_on=True)

    worker_spans = _spans(ticks, end, lambda x: x.worker)
    for span in worker_spans:
        bar(0, span, "#c9c9c9", str(span.value))
    if not worker_spans:
        ax.text(start, 0, "  (the run log does not say what the worker did)", va="center", fontsize=_FONT_SIZE - 0.5,
                color="#777777", family=_FONT)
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
        ax.text(log.outcome.t, -0.55, _short(text, 70), ha="right" if log.outcome.t > (start + end) / 2 else "left",
                va="top", color=colour, fontsize=_FONT_SIZE, fontweight="bold", family=_FONT)
    header = log.header
    head = title or " · ".join(x for x in (
        f"run of {header.task}" if header.task else "run",
        f"policy {Path(header.policy).name}" if header.policy else "",
        f"subject {header.extra['subject']}" if "subject" in header.extra else "",
        f"seed {header.extra['seed']}" if "seed" in header.extra else "",
        f"{len(ticks)} ticks") if x)
    fig.text(left, 1 - 0.3 / height, head, fontsize=12, fontweight="bold", va="center", family=_FONT)
    handles = [Patch(facecolor=c, label=f"waiting: {_short(cause, 60)}") for cause, c in cause_colours.items()]
    if handles:
        fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(left, 0.0), ncol=2, fontsize=_FONT_SIZE - 0.5,
                   frameon=False, title="why the robot waited", title_fontsize=_FONT_SIZE)
    if shown:
        fig.legend(handles=list(shown.values()), labels=list(shown), loc="upper right",
                   bbox_to_anchor=(0.97, 1 - 0.5 / height), ncol=len(shown), fontsize=_FONT_SIZE - 0.5, frameon=False)
    return fig


def render_run(log: RunLog, path: str | Path, *, title: str | None = None) -> Rendered:
    """Draw a run's timeline to ``path`` (.png or .svg): lanes for the worker's activity, the robot's active
    behaviour (hatched while halted), the decision, the waits coloured by their cause, every guard's value, the
    events and the outcome."""
    target = Path(path)
    fmt = picture_format(target, ("png", "svg"))
    if not target.parent.is_dir():
        raise FileNotFoundError(f"cannot write {target}: no directory {target.parent}")
    if not log.ticks:
        raise ValueError(f"{log.path}: the run log has no tick records; nothing to draw")
    _run_figure(log, title).savefig(target, format=fmt)
    return Rendered(target, "matplotlib")
