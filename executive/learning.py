"""Policy extraction from a demonstration (paper section 3.2.2).

1. Frames become semantic graphs; a relation whose presence flips and flips back within ``flicker_window``
   seconds (contact flicker) is smoothed away first.
2. A frame whose graph differs from the previous one is a *key graph*.
3. Key graphs are serialised into a state tree by Algorithm 1: a graph equal to the current node's parent is a
   rollback (go back up), one equal to a child re-enters that child, anything else becomes a new child.
4. Each robot behaviour call is assigned, by its start time, to the preceding key graph s and the succeeding one
   s'. Calls that share (s, s') are adjacent and are merged into one combined behaviour. Every other change of
   state becomes a transition with no behaviour: another agent (the worker) caused it.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from executive.esec import ESECModel, Policy, Provenance, SkillCall, State, Transition
from executive.recording import BehaviourCall, Frame, Recording, read_recording
from executive.world import Relation, SemanticGraph

DEFAULT_FLICKER_WINDOW = 0.25
"""Seconds within which a relation that appears and disappears again (or the reverse) is flicker."""


@dataclass
class LearningReport:
    """What learning noticed: calls it could not place, and how much flicker it smoothed."""

    warnings: list[str] = field(default_factory=list)
    flicker_removed: int = 0


def smooth_flicker(frames: Sequence[Frame], window: float) -> list[frozenset[Relation]]:
    """Per-frame relation sets with short-lived changes removed.

    For every relation, a run of frames in which it is present (or absent) that lasts less than ``window``
    seconds and is bounded on both sides by the opposite value is flipped to that value. The first and last runs
    are never changed: a change that does not revert is real.
    """
    if not frames or window <= 0:
        return [f.relations for f in frames]
    times = [f.t for f in frames]
    every: set[Relation] = set().union(*(f.relations for f in frames))
    present: dict[Relation, list[bool]] = {r: [r in f.relations for f in frames] for r in every}
    n = len(frames)
    for values in present.values():
        runs: list[tuple[int, int]] = []  # [start, end) indices of runs of equal value
        start = 0
        for i in range(1, n + 1):
            if i == n or values[i] != values[start]:
                runs.append((start, i))
                start = i
        for k in range(1, len(runs) - 1):
            s, e = runs[k]
            duration = times[e] - times[s]  # until the value reverts
            if duration < window:
                for i in range(s, e):
                    values[i] = not values[i]
    return [frozenset(r for r in every if present[r][i]) for i in range(n)]


@dataclass
class _TreeNode:
    id: str
    graph: SemanticGraph
    parent: _TreeNode | None
    first_t: float
    children: list[_TreeNode] = field(default_factory=list)


def serialise_key_graphs(key_graphs: Sequence[tuple[float, SemanticGraph]]) -> tuple[list[_TreeNode], list[tuple[float, _TreeNode]]]:
    """Algorithm 1: the state tree of the key graphs, and the node visited at each key time."""
    if not key_graphs:
        raise ValueError("no key graphs to serialise: the recording has no frames")
    t0, g0 = key_graphs[0]
    root = _TreeNode("s0", g0, None, t0)
    nodes = [root]
    path = [(t0, root)]
    current = root
    for t, graph in key_graphs[1:]:
        if graph.key() == current.graph.key():
            continue
        if current.parent is not None and graph.key() == current.parent.graph.key():
            current = current.parent
        else:
            child = next((c for c in current.children if c.graph.key() == graph.key()), None)
            if child is None:
                child = _TreeNode(f"s{len(nodes)}", graph, current, t)
                current.children.append(child)
                nodes.append(child)
            current = child
        path.append((t, current))
    return nodes, path


def key_graphs_of(frames: Sequence[Frame], window: float) -> tuple[list[tuple[float, SemanticGraph]], int]:
    """Key graphs (time of change, graph) after flicker smoothing, and how many relation flips were removed."""
    smoothed = smooth_flicker(frames, window)
    removed = sum(len(f.relations ^ s) for f, s in zip(frames, smoothed))
    keys: list[tuple[float, SemanticGraph]] = []
    last: frozenset[Relation] | None = None
    for frame, rels in zip(frames, smoothed):
        if rels != last:
            keys.append((frame.t, SemanticGraph.of(rels)))
            last = rels
    return keys, removed


def learn_model(
    recording: Recording, *, flicker_window: float = DEFAULT_FLICKER_WINDOW, name: str | None = None
) -> tuple[ESECModel, LearningReport]:
    """The ESEC model of one demonstration."""
    report = LearningReport()
    keys, report.flicker_removed = key_graphs_of(recording.frames, flicker_window)
    if not keys:
        raise ValueError(f"{recording.path}: the recording has no frame records to learn from")
    nodes, path = serialise_key_graphs(keys)
    times = [t for t, _ in path]
    source = recording.path

    # Robot calls -> (preceding path index, succeeding path index).
    calls_by_step: dict[int, list[BehaviourCall]] = {}
    for call in recording.behaviours:
        k = bisect.bisect_right(times, call.t) - 1
        if k < 0:
            report.warnings.append(
                f"{source}:{call.line}: behaviour {call.name!r} at t={call.t} starts before the first frame; ignored"
            )
            continue
        if k + 1 >= len(path):
            report.warnings.append(
                f"{source}:{call.line}: behaviour {call.name!r} at t={call.t} is followed by no change of state; "
                "ignored"
            )
            continue
        calls_by_step.setdefault(k, []).append(call)

    transitions: list[Transition] = []
    index: dict[tuple[str, str, tuple[tuple[str, str], ...]], Transition] = {}
    for k in range(len(path) - 1):
        (_, a), (t_next, b) = path[k], path[k + 1]
        calls = tuple(SkillCall(c.name, dict(c.params)) for c in calls_by_step.get(k, []))
        t_prov = calls_by_step[k][0].t if k in calls_by_step else t_next
        sig = (a.id, b.id, tuple((c.name, repr(sorted(c.params.items()))) for c in calls))
        if sig in index:
            continue
        transition = Transition(f"t{len(transitions)}", a.id, b.id, calls, None, Provenance(source, t_prov))
        index[sig] = transition
        transitions.append(transition)

    header = recording.header
    states = {
        n.id: State(n.id, n.graph, n.parent.id if n.parent else None, Provenance(source, n.first_t)) for n in nodes
    }
    model = ESECModel(
        name=name or Path(source).stem,
        task=header.task,
        robot=header.robot,
        vocabulary=header.vocabulary,
        variables=dict(header.variables),
        states=states,
        transitions=transitions,
        initial=path[0][1].id,
        final=path[-1][1].id,
        source=source,
    )
    return model, report


def learn(
    paths: Iterable[str | Path], *, flicker_window: float = DEFAULT_FLICKER_WINDOW
) -> tuple[Policy, list[LearningReport]]:
    """Learn one model per recording, side by side in one policy."""
    models: list[ESECModel] = []
    reports: list[LearningReport] = []
    names: set[str] = set()
    for path in paths:
        recording = read_recording(path)
        name = Path(path).stem
        base, i = name, 2
        while name in names:
            name, i = f"{base}_{i}", i + 1
        names.add(name)
        model, report = learn_model(recording, flicker_window=flicker_window, name=name)
        report.warnings[:0] = recording.warnings
        models.append(model)
        reports.append(report)
    if not models:
        raise ValueError("no recording given to learn from")
    return Policy(models), reports
