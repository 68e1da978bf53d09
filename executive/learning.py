"""Policy extraction from demonstrations (paper section 3.2.2), merged across demonstrations.

1. Frames become semantic graphs; a relation whose presence flips and flips back within ``flicker_window``
   seconds (contact flicker) is smoothed away first.
2. A frame whose graph differs from the previous one is a *key graph*.
3. Key graphs become states. Algorithm 1 serialises them into a tree, merging a graph equal to the current node's
   parent (a rollback) or to one of its children; here **every** key graph equal to a known state's graph is that
   state, whenever and in whichever demonstration it occurs. This includes Algorithm 1's merges (a rollback returns
   to an equal graph) and also merges a graph reached again by another route — e.g. a worker who walks past the
   wall and comes back to where they were — which Algorithm 1 would keep as a second node with the same graph, so
   that at run time the two are indistinguishable yet may map to different behaviours (waiting for ever). The
   states therefore form a graph, not a tree; ``parent`` keeps the state each was first entered from, and
   :func:`serialise_key_graphs` (Algorithm 1 as published) is kept for comparison.
4. Each robot behaviour call is assigned, by its start time, to the preceding key graph s and the succeeding one
   s'. Calls that share (s, s') are adjacent and are merged into one combined behaviour. Every other change of
   state becomes a transition with no behaviour: another agent (the worker) caused it.
5. A transition seen again (same s, s' and calls with the same parameters) is one transition with another
   occurrence: every occurrence keeps its provenance (recording, time) and its *dwell* — how long the demonstration
   stayed in s before the change (or before the robot's call). Decisions use the dwell times
   (:mod:`executive.decision`, patience).

Several recordings of the same task (same entities and relation types) are learned into one model this way.

What learning knows of the skills comes from the catalogue it is handed (``skills=``, a
:class:`~executive.catalogue.SkillCatalogue`): the goal keys of the skills a recording calls say which monitored
variables index places (:func:`place_variables`), and a call of a skill the catalogue lacks is an error. Without a
catalogue only the recorded calls' own parameters count, and any skill name is taken as it is.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from executive.catalogue import SkillCatalogue, unknown_skill
from executive.esec import ESECModel, Policy, Provenance, SkillCall, State, Transition
from executive.events import EventName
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
    children: list[_TreeNode] = field(default_factory=list)


def serialise_key_graphs(key_graphs: Sequence[tuple[float, SemanticGraph]]) -> tuple[list[_TreeNode], list[tuple[float, _TreeNode]]]:
    """Algorithm 1: the state tree of the key graphs, and the node visited at each key time."""
    if not key_graphs:
        raise ValueError("no key graphs to serialise: the recording has no frames")
    t0, g0 = key_graphs[0]
    root = _TreeNode("s0", g0, None)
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
                child = _TreeNode(f"s{len(nodes)}", graph, current)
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


@dataclass
class _StateNode:
    id: str
    graph: SemanticGraph
    parent: str | None
    seen: list[Provenance] = field(default_factory=list)
    after: set[str] = field(default_factory=set)


def _check_compatible(first: Recording, other: Recording) -> None:
    """Recordings merged into one model must speak of the same entities and relation types."""
    a, b = first.header.vocabulary, other.header.vocabulary
    if set(a.entities) != set(b.entities):
        only_a = sorted(set(a.entities) - set(b.entities))
        only_b = sorted(set(b.entities) - set(a.entities))
        raise ValueError(f"{other.path}: its entities differ from {first.path}'s (only in {first.path}: "
                         f"{', '.join(only_a) or '-'}; only here: {', '.join(only_b) or '-'}); learn them "
                         "separately (--separate)")
    for eid, entity in a.entities.items():
        theirs = b.entities[eid]
        if (entity.type, entity.category) != (theirs.type, theirs.category):
            raise ValueError(f"{other.path}: entity {eid} is a {theirs.category.value} {theirs.type!r} there but a "
                             f"{entity.category.value} {entity.type!r} in {first.path}")
    if dict(a.relation_kinds) != dict(b.relation_kinds):
        raise ValueError(f"{other.path}: its relation types differ from {first.path}'s")
    if first.header.task != other.header.task or first.header.robot != other.header.robot:
        raise ValueError(f"{other.path}: task {other.header.task!r} / robot {other.header.robot!r}, but "
                         f"{first.path} has task {first.header.task!r} / robot {first.header.robot!r}")


def learn_model(
    recordings: Recording | Sequence[Recording], *, flicker_window: float = DEFAULT_FLICKER_WINDOW,
    name: str | None = None, agent: str | None = None, skills: SkillCatalogue | None = None
) -> tuple[ESECModel, LearningReport]:
    """The ESEC model of one or more demonstrations of the same task, merged into one state graph.

    ``agent``: the robot whose policy to learn (default: the header's ``robot``). Its calls are its behaviours;
    every other change of state, the other robots' calls included, is another agent's. ``skills``: the catalogue
    the calls are skills of (see the module doc; :class:`~executive.catalogue.UnknownSkillError` for a call it
    lacks)."""
    recs = [recordings] if isinstance(recordings, Recording) else list(recordings)
    if not recs:
        raise ValueError("no recording given to learn from")
    for other in recs[1:]:
        _check_compatible(recs[0], other)
    if agent is not None:
        recs = [_of_agent(rec, agent) for rec in recs]
    report = LearningReport()
    nodes: dict[object, _StateNode] = {}
    transitions: list[Transition] = []
    index: dict[tuple[str, str, tuple[tuple[str, str], ...]], int] = {}
    initial = final = ""
    finals: list[str] = []
    lasts: list[str] = []
    for rec in sorted(recs, key=is_correction):  # demonstrations first: the initial state is the first one's
        path = _state_path(rec, flicker_window, nodes, report)
        if not initial and not is_correction(rec):
            initial = path[0][1].id
        lasts.append(path[-1][1].id)
        if completed(rec) is True or (completed(rec) is None and not is_correction(rec)):
            finals.append(path[-1][1].id)
        steps = _add_transitions(rec, path, transitions, index, report, skills)
        last = ""
        for (_, node), behaviour in zip(path, steps + [None]):
            node.after.add(last)
            last = behaviour or last
    if not initial:  # corrections only: the first one's first state
        initial = next(iter(nodes.values())).id
    if not finals:  # no recording says it completed the task: their last states are all there is
        report.warnings.append("no recording completed the task; the last state of each is taken as final")
        finals = lasts
    final = finals[0]
    first = recs[0]
    states = {n.id: State(n.id, n.graph, n.parent, n.seen[0], tuple(n.seen), frozenset(n.after))
              for n in nodes.values()}
    variables: dict[str, str] = {}
    for rec in recs:
        variables.update(rec.header.variables)
    model = ESECModel(
        name=name or Path(first.path).stem,
        task=first.header.task,
        robot=first.header.robot,
        vocabulary=first.header.vocabulary,
        variables=variables,
        states=states,
        transitions=transitions,
        initial=initial,
        final=final,
        source=first.path,
        sources=tuple(r.path for r in recs),
        finals=tuple(dict.fromkeys(finals)),
    )
    return model, report


def _of_agent(rec: Recording, agent: str) -> Recording:
    """The recording as ``agent``'s demonstration: its calls only, and it the robot (the others' calls and safety
    records are dropped: to it, the other robots are other agents)."""
    entities = rec.header.vocabulary.entities
    if agent not in entities or entities[agent].category.value != "agent":
        agents = [e.id for e in entities.values() if e.category.value == "agent"]
        raise ValueError(f"{rec.path}: {agent!r} is not an agent of the recording; its agents: {', '.join(agents)}")
    robot = rec.header.robot
    calls = [c for c in rec.behaviours if c.made_by(agent, robot)]
    others = [r for r in rec.others if r.get("kind") != "safety" or r.get("agent", robot) == agent]
    return replace(rec, header=replace(rec.header, robot=agent), behaviours=calls, others=others)


def _state_path(rec: Recording, window: float, nodes: dict[object, _StateNode],
                report: LearningReport) -> list[tuple[float, _StateNode]]:
    """The states a recording passes through, in order (one entry per change), creating the new ones: a key graph
    equal to any state's graph is that state."""
    keys, removed = key_graphs_of(rec.frames, window)
    report.flicker_removed += removed
    if not keys:
        raise ValueError(f"{rec.path}: the recording has no frame records to learn from")
    path: list[tuple[float, _StateNode]] = []
    for t, graph in keys:
        node = nodes.get(graph.key())
        previous = path[-1][1] if path else None
        if node is None:
            node = _StateNode(f"s{len(nodes)}", graph, previous.id if previous else None)
            nodes[graph.key()] = node
        if node is previous:
            continue
        node.seen.append(Provenance(rec.path, t))
        path.append((t, node))
    return path


CORRECTION = "correction"
"""The header ``purpose`` of a correction recording (``wrc run --takeover``)."""


def is_correction(rec: Recording) -> bool:
    """Whether the recording is a correction (its header's ``purpose`` is ``correction``): the part of an episode
    around an operator's takeover. It starts wherever the executive got stuck, not at the task's initial state, and
    may end at a hand-back: its states join the demonstrations' by graph equality like any other recording's (a key
    graph equal to a known state's is that state); it gives the model no initial state while a demonstration does,
    and its last state is final only when its outcome record says the task was completed."""
    return rec.header.extra.get("purpose") == CORRECTION


def completed(rec: Recording) -> bool | None:
    """Whether the recording's outcome record says the task was completed (None: it has none). The last state of
    a demonstration that failed is not a final state of the task."""
    outcomes = [r for r in rec.others if r.get("kind") == "outcome"]
    return bool(outcomes[-1].get("success")) if outcomes else None


_INDEXED = re.compile(r"^(\w+?)_(\d+)$")


def place_variables(rec: Recording, skills: SkillCatalogue | None = None) -> frozenset[str]:
    """The monitored variables that index places: those a skill takes as a goal parameter (``slot`` of
    ``position``): the parameters the recording's calls use and, with ``skills``, the goal keys of the skills they
    call (:attr:`~executive.catalogue.SkillInfo.goal_keys`). A call of a skill ``skills`` lacks is an
    :class:`~executive.catalogue.UnknownSkillError` naming the call and listing the known skills."""
    names = {k for call in rec.behaviours for k in call.params}
    if skills is not None:
        known = skills.names()
        for call in rec.behaviours:
            if call.name not in known:
                raise unknown_skill(call.name, known, f"{rec.path}:{call.line}: the recording calls an ")
            names.update(skills.info(call.name).goal_keys)
    return frozenset(names) & frozenset(rec.header.variables)


def _variables_at(rec: Recording, frame_times: list[float], t: float) -> Mapping[str, Any]:
    i = bisect.bisect_right(frame_times, t) - 1
    return rec.frames[max(0, i)].variables if rec.frames else {}


def generalise_params(params: Mapping[str, Any], variables: Mapping[str, Any],
                      places: Iterable[str]) -> dict[str, Any]:
    """A call's parameters with every place named after a place index re-bound to that index: ``installation_0``
    when the monitored variable ``slot`` was 0 becomes ``installation_{slot}`` (the place of the current slot,
    filled in when the call starts: :meth:`executive.leaves.SkillLeaf`), so a demonstration whose operator drove
    to ``installation_0`` drives to the next free slot for the next panel. Only variables that index places
    (:func:`place_variables`) are used; a value that two of them could explain is kept as it is."""
    out = dict(params)
    for key, value in params.items():
        m = _INDEXED.match(value) if isinstance(value, str) else None
        if m is None:
            continue
        index = int(m.group(2))
        matches = [v for v in sorted(places) if isinstance(variables.get(v), (int, float))
                   and not isinstance(variables.get(v), bool) and variables[v] == index and v != key]
        if len(matches) == 1:
            out[key] = f"{m.group(1)}_{{{matches[0]}}}"
    return out


HELD_AT_START = 0.25
"""A call the safety layer held within this many seconds of its start had not moved yet."""


def held_calls_released(rec: Recording, report: LearningReport | None = None) -> list[BehaviourCall]:
    """The recording's calls, each one the safety layer held before it moved (a ``safety`` record
    ``safety_hold`` within :data:`HELD_AT_START` s of the call) dated from when the layer let it go
    (``safety_resume``): that is when the robot acted, in the state it acted in. Learning the call at its original
    time would teach the policy to act where acting was unsafe (the worker too close); a call held later, while it
    moved, keeps its time. A held call never let go is dropped: it did nothing."""
    events = sorted((float(r.get("t", 0.0)), str(r.get("event")), str(r.get("skill")))
                    for r in rec.others if r.get("kind") == "safety")
    if not events:
        return list(rec.behaviours)
    out: list[BehaviourCall] = []
    for call in rec.behaviours:
        hold = next((t for t, e, skill in events if e == EventName.SAFETY_HOLD and skill == call.name
                     and call.t <= t <= call.t + HELD_AT_START), None)
        if hold is None:
            out.append(call)
            continue
        resume = next((t for t, e, skill in events if e == EventName.SAFETY_RESUME and skill == call.name and t >= hold),
                      None)
        if report is not None:
            report.warnings.append(
                f"{rec.path}:{call.line}: behaviour {call.name!r} at t={call.t} was held by the safety layer "
                + (f"until t={resume}; learned from then" if resume is not None else "and never let go; ignored"))
        if resume is not None:
            out.append(replace(call, t=resume))
    return sorted(out, key=lambda c: c.t)


def _add_transitions(rec: Recording, path: list[tuple[float, _StateNode]], transitions: list[Transition],
                     index: dict[tuple[str, str, tuple[tuple[str, str], ...]], int],
                     report: LearningReport, skills: SkillCatalogue | None) -> list[str | None]:
    """Each change of state along ``path`` is a transition: the robot's, when calls began in the state before it
    (adjacent calls merge into one combined behaviour), else another agent's. Repeated ones add an occurrence.
    Returns the robot behaviour of each step (None where another agent acted)."""
    source = rec.path
    times = [t for t, _ in path]
    frame_times = [f.t for f in rec.frames]
    places = place_variables(rec, skills)
    calls_by_step: dict[int, list[BehaviourCall]] = {}
    for call in held_calls_released(rec, report):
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
    steps: list[str | None] = []
    for k in range(len(path) - 1):
        (t_a, a), (t_next, b) = path[k], path[k + 1]
        calls = tuple(SkillCall(c.name, generalise_params(c.params, _variables_at(rec, frame_times, c.t), places))
                      for c in calls_by_step.get(k, []))
        steps.append("+".join(c.name for c in calls) or None)
        t_prov = calls_by_step[k][0].t if k in calls_by_step else t_next
        dwell = round(t_prov - t_a, 4)
        sig = (a.id, b.id, tuple((c.name, repr(sorted(c.params.items()))) for c in calls))
        prov = Provenance(source, t_prov)
        if sig in index:
            i = index[sig]
            old = transitions[i]
            transitions[i] = replace(old, seen=old.seen + (prov,), dwell=old.dwell + (dwell,))
            continue
        index[sig] = len(transitions)
        transitions.append(Transition(f"t{len(transitions)}", a.id, b.id, calls, None, prov, (prov,), (dwell,)))
    return steps


def learn(
    paths: Iterable[str | Path], *, flicker_window: float = DEFAULT_FLICKER_WINDOW, separate: bool = False,
    agent: str | None = None, skills: SkillCatalogue | None = None
) -> tuple[Policy, list[LearningReport]]:
    """Learn a policy from recordings: one model merged from all of them (default), or with ``separate`` one model
    per recording, side by side. ``agent``: whose policy (default: each recording header's ``robot``). ``skills``:
    the catalogue the recordings' calls are skills of (:func:`learn_model`)."""
    recordings: list[Recording] = []
    reports: list[LearningReport] = []
    for path in paths:
        recordings.append(read_recording(path))
    if not recordings:
        raise ValueError("no recording given to learn from")
    if not separate:
        name = Path(recordings[0].path).stem if len(recordings) == 1 else f"merged_{len(recordings)}"
        model, report = learn_model(recordings, flicker_window=flicker_window, name=name, agent=agent, skills=skills)
        report.warnings[:0] = [w for r in recordings for w in r.warnings]
        return Policy([model]), [report]
    models: list[ESECModel] = []
    names: set[str] = set()
    for recording in recordings:
        name = Path(recording.path).stem
        base, i = name, 2
        while name in names:
            name, i = f"{base}_{i}", i + 1
        names.add(name)
        model, report = learn_model(recording, flicker_window=flicker_window, name=name, agent=agent, skills=skills)
        report.warnings[:0] = recording.warnings
        models.append(model)
        reports.append(report)
    return Policy(models), reports
