"""The picture of an ESEC model's state graph: states as boxes listing their relations, laid out in rows that
snake, robot transitions bold blue labelled with the behaviour and its guards, the other agents' dashed grey
labelled with the change::

    render_esec(model, "esec.svg", guards=guards, skills=skills)   # .png, .svg or .dot, by extension
    esec_dot(model)                                                 # the DOT source, with the layout pinned

Labelling a behaviour with its guards needs the skill catalogue (``skills``: what each skill moves, for the guards
of ``attach.motion``).

Graphviz draws it when installed, matplotlib otherwise (the back-ends: :mod:`executive.picture`).
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive import picture
from executive.picture import CHAR_W, FONT, FONT_SIZE

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from executive.catalogue import SkillCatalogue
    from executive.esec import ESECModel
    from executive.guards import GuardSet

__all__ = ["ROBOT_COLOUR", "WORKER_COLOUR", "esec_dot", "relation_summary", "render_esec"]

ROBOT_COLOUR = "#1565c0"
"""Colour of the robot's transitions."""
WORKER_COLOUR = "#8a8a8a"
"""Colour of the other agents' transitions."""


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
        box.w, box.h = picture.box_size([title, *body])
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


def _check_skills(guards: GuardSet | None, skills: SkillCatalogue | None) -> None:
    if guards is not None and skills is None:
        raise ValueError("labelling the ESEC picture with its guards needs the skill catalogue (skills=): what each "
                         "skill moves says which motion guards it gets")


def _transition_label(model: ESECModel, transition: Any, guards: GuardSet | None,
                      skills: SkillCatalogue | None) -> str:
    if transition.is_robot:
        label = str(transition.behaviour)
        if guards is not None and skills is not None:
            from executive.compiler import behaviour_moves

            names = guards.attached(behaviour=transition.behaviour, transition=transition.id,
                                    moves=behaviour_moves(transition.calls, skills))
            if names:
                label += f"\n[{', '.join(names)}]"
        return label
    src, dst = model.states[transition.source].graph.relations, model.states[transition.target].graph.relations
    change = [f"+{_relation_text(r)}" for r in sorted(dst - src)] + [f"−{_relation_text(r)}" for r in sorted(src - dst)]
    return "\n".join(change[:3] + (["…"] if len(change) > 3 else [])) or "(no change)"


def esec_dot(model: ESECModel, guards: GuardSet | None = None, skills: SkillCatalogue | None = None) -> str:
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
             f"label={picture.dot_quote(caption)}, labelloc=t];",
             '  node [shape=box, style="rounded,filled", fontname="Helvetica", fontsize=9];',
             '  edge [fontname="Helvetica", fontsize=9];']
    for box in boxes.values():
        label = (picture.dot_quote(box.title)[1:-1] + "\\n"
                 + "".join(picture.dot_quote(b)[1:-1] + "\\l" for b in box.body))
        fill = "#d4e6f7" if box.robot else "#f5f5f5"
        pen = 2.4 if box.initial or box.final else 1.0
        lines.append(f'  "{box.id}" [label="{label}", pos="{box.x:.2f},{height - box.y:.2f}!", '
                     f'fillcolor="{fill}", penwidth={pen}];')
    _check_skills(guards, skills)
    for t in model.transitions:
        text = picture.dot_quote(_transition_label(model, t, guards, skills))
        if t.is_robot:
            lines.append(f'  "{t.source}" -> "{t.target}" [label={text}, color="{ROBOT_COLOUR}", '
                         f'fontcolor="{ROBOT_COLOUR}", penwidth=2.6];')
        else:
            lines.append(f'  "{t.source}" -> "{t.target}" [label={text}, color="{WORKER_COLOUR}", '
                         f'fontcolor="#555555", style=dashed];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def _esec_figure(model: ESECModel, guards: GuardSet | None, skills: SkillCatalogue | None) -> Figure:
    from matplotlib.patches import FancyArrowPatch

    boxes, common, width, height = _esec_layout(model)
    foot = 0.35 + 0.2 * len(textwrap.wrap(", ".join(common), int(max(width - 1, 4) / CHAR_W))) if common else 0.3
    fig, ax = picture.new_figure(max(width, 7.0), height + foot + 0.3)
    ax.text(0.4, 0.45, f"ESEC model {model.name}  (task {model.task}):  {len(model.states)} states, "
            f"{len(model.transitions)} transitions, {len(model.robot_transitions)} by the robot",
            fontsize=12, fontweight="bold", va="center", family=FONT)
    _check_skills(guards, skills)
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
        label = _transition_label(model, t, guards, skills)
        mx, my = (start[0] + end[0]) / 2, (start[1] + end[1]) / 2
        ax.text(mx, my - (0.14 if same_row else 0), label, ha="center", va="bottom" if same_row else "center",
                fontsize=FONT_SIZE if robot else FONT_SIZE - 1.5, family=FONT,
                fontweight="bold" if robot else "normal", color=ROBOT_COLOUR if robot else "#555555", zorder=4,
                bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    for box in boxes.values():
        picture.draw_box(ax, box.x, box.y, box.w, box.h, box.title, box.body,
                         "#d4e6f7" if box.robot else "#f5f5f5", lw=2.4 if box.initial or box.final else 1.0)
    y = height + 0.15
    picture.legend(ax, 0.4, y,
                   [("state where the robot acts", "#d4e6f7"), ("state where another agent acts", "#f5f5f5")],
                   "states:")
    ax.plot([width * 0.62, width * 0.62 + 0.4], [y, y], color=ROBOT_COLOUR, lw=2.6)
    ax.text(width * 0.62 + 0.5, y, "robot behaviour", va="center", fontsize=FONT_SIZE - 0.5, family=FONT)
    ax.plot([width * 0.62 + 1.9, width * 0.62 + 2.3], [y, y], color=WORKER_COLOUR, lw=1.2, linestyle=(0, (4, 2)))
    ax.text(width * 0.62 + 2.4, y, "other agent (change)", va="center", fontsize=FONT_SIZE - 0.5, family=FONT)
    if common:
        wrapped = textwrap.wrap("In every state: " + ", ".join(common), int(max(width - 1, 4) / CHAR_W))
        ax.text(0.4, y + 0.3, "\n".join(wrapped), va="top", fontsize=FONT_SIZE - 0.5, family=FONT,
                color="#444444")
    return fig


def render_esec(model: ESECModel, path: str | Path, *, guards: GuardSet | None = None,
                skills: SkillCatalogue | None = None, renderer: str = "auto") -> picture.Rendered:
    """Draw an ESEC model's state graph to ``path`` (.png, .svg or .dot); with ``guards`` (and the ``skills`` they
    guard) each robot behaviour is labelled with its guards."""
    _check_skills(guards, skills)
    return picture.write_picture(path, lambda: esec_dot(model, guards, skills),
                                 lambda: _esec_figure(model, guards, skills), renderer)

