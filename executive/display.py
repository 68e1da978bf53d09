"""The picture of a compiled behaviour tree, after ``py_trees.display``: boxes top-down, guards with their
condition, skill leaves with their goal, coloured by kind or by the statuses of one tick::

    render_tree(root, "tree.png", statuses=runlog.tick_at(12.0).statuses)   # colour by status at t = 12 s
    tree_dot(root)                                                          # the DOT source

Graphviz's ``dot`` draws it when installed, matplotlib (a dependency) otherwise; the format is the file's
extension: ``.png``, ``.svg`` or ``.dot`` (DOT source, written without Graphviz). The back-ends are shared with
the other pictures (:mod:`executive.picture`); the ESEC state graph is :mod:`executive.esec_picture`, a run's
timeline :mod:`executive.timeline`.

The functions are generic over py_trees trees: what they draw of a node is its
:class:`~executive.node_description.NodeDescription` (:func:`~executive.node_description.describe`): its kind, a
guard's condition, a skill leaf's skill and goal, as the executive's nodes describe themselves; any other node as
its py_trees class says.
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import py_trees

from executive.node_description import NodeKind, describe
from executive.statuses import node_keys
from executive.picture import (
    FONT,
    STATUS_COLOURS,
    Rendered,
    box_size,
    dot_quote,
    draw_box,
    legend,
    new_figure,
    short,
    write_picture,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["KIND_COLOURS", "STATUS_COLOURS", "NodeView", "Rendered", "render_tree", "tree_dot", "tree_view"]

KIND_COLOURS: Mapping[str, str] = {  # one per NodeKind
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


def tree_view(root: py_trees.behaviour.Behaviour, statuses: Mapping[str, str] | None = None,
              wrap: int = 34) -> NodeView:
    """The drawable view of a py_trees tree. With ``statuses`` (a run log's: node key → status, the key being the
    node's name, or its path where names repeat: :func:`executive.statuses.node_keys`) every node gets one; a node
    without one there is INVALID (not ticked)."""
    keys = node_keys(root)

    def view(node: py_trees.behaviour.Behaviour) -> NodeView:
        described = describe(node)
        kind = described.kind
        detail: list[str] = []
        if kind is NodeKind.GUARD:
            detail = textwrap.wrap(_pretty_expression(described.expression or ""), wrap) or [""]
        elif kind is NodeKind.SKILL:
            if described.skill is not None and described.skill != node.name:
                detail.append(f"skill: {described.skill}")
            detail += [f"{k} = {short(v)}" for k, v in list(described.goal.items())[:4]]
        elif kind is NodeKind.DECORATOR:
            detail.append(type(node).__name__)
        elif kind in (NodeKind.SEQUENCE, NodeKind.SELECTOR) and isinstance(
                node, (py_trees.composites.Sequence, py_trees.composites.Selector)) and node.memory:
            detail.append("(with memory)")
        status = None if statuses is None else statuses.get(keys[node.id], "INVALID")
        return NodeView(node.name, kind.value, detail, status, [view(c) for c in node.children])

    return view(root)



def tree_dot(root: py_trees.behaviour.Behaviour, statuses: Mapping[str, str] | None = None,
             title: str | None = None) -> str:
    """DOT source of the tree: shapes after py_trees.display (sequence box, selector octagon, decorator ellipse),
    guards as hexagons labelled with their condition, skills as boxes with their goal; filled by status when
    ``statuses`` are given, by kind otherwise."""
    top = tree_view(root, statuses)
    lines = ["digraph tree {",
             '  graph [ordering=out, rankdir=TB, nodesep=0.25, ranksep=0.45, fontname="Helvetica", fontsize=12'
             + (f", label={dot_quote(title)}, labelloc=t" if title else "") + "];",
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
        lines.append(f"  n{i} [label={dot_quote(label)}, shape={_DOT_SHAPES[node.kind]}, style={style}, "
                     f'fillcolor="{fill}"{pen}];')
    for node in top.walk():
        for child in node.children:
            lines.append(f"  {ids[id(node)]} -> {ids[id(child)]};")
    lines.append("}")
    return "\n".join(lines) + "\n"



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
        w, h = box_size([title_line + "  ", *body])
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
    fig, ax = new_figure(fig_w, fig_h)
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
            draw_box(ax, x, y0, w, h, title_line, body, fill, edge="#b8860b", lw=2.0,
                      style="round4,pad=0,rounding_size=0.15")
        elif node.kind in ("condition", "action", "decorator"):
            draw_box(ax, x, y0, w, h, title_line, body, fill, style="round,pad=0,rounding_size=0.2")
        else:
            draw_box(ax, x, y0, w, h, title_line, body, fill, lw=1.4 if node.kind == "skill" else 1.0)
    if title:
        ax.text(fig_w / 2, margin + 0.15, title, ha="center", va="center", fontsize=12, fontweight="bold",
                family=FONT)
    if any(n.status for n in top.walk()):
        legend(ax, margin, fig_h - legend_h / 2 - 0.05, [(s.lower(), c) for s, c in STATUS_COLOURS.items()],
                "status:")
    else:
        kinds = [("sequence →", KIND_COLOURS["sequence"]), ("selector ?", KIND_COLOURS["selector"]),
                 ("guard", KIND_COLOURS["guard"]), ("skill", KIND_COLOURS["skill"]),
                 ("condition / action", KIND_COLOURS["action"])]
        legend(ax, margin, fig_h - legend_h / 2 - 0.05, kinds, "nodes:")
    return fig


def render_tree(root: py_trees.behaviour.Behaviour, path: str | Path, *,
                statuses: Mapping[str, str] | None = None, title: str | None = None,
                renderer: str = "auto") -> Rendered:
    """Draw a py_trees tree to ``path`` (.png, .svg or .dot), coloured by ``statuses`` (node name → status) when
    given. ``renderer``: ``auto`` (Graphviz when installed, matplotlib otherwise), ``graphviz`` or ``matplotlib``."""
    return write_picture(path, lambda: tree_dot(root, statuses, title),
                         lambda: _tree_figure(tree_view(root, statuses), title), renderer)

