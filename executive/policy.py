"""The policy file (YAML, ``wrc-policy/1``): learned ESEC models a person can read and diff.

Writing is deterministic (sorted relations, states in tree order) so two learnings of one recording give the same
file. Loading validates as strictly as the recording reader: every problem is reported as
``FILE:LINE: field: expected ..., found ...`` and nothing is built from a bad file.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from executive.esec import ESECModel, Policy, Provenance, SkillCall, State, Transition
from executive.problems import FileProblems, Problems, short
from executive.world import Category, Entity, RelationKind, SemanticGraph, Vocabulary
from executive.yamlfile import line_of, load_mapping, unknown_keys

if TYPE_CHECKING:
    from executive.guards import GuardSchema

FORMAT = "wrc-policy/1"


class PolicyError(FileProblems):
    """A policy file that cannot be used; ``problems`` holds one ``FILE:LINE: field: ...`` line per problem."""

    what = "policy"


# --------------------------------------------------------------------------------------------------- writing


def _model_to_dict(model: ESECModel) -> dict[str, Any]:
    vocab = model.vocabulary
    relation_kind = {name: kind.value for name, kind in vocab.relation_kinds.items()}
    sources = list(model.sources or (model.source,))
    merged = len(sources) > 1

    def occurrences(seen: Sequence[Provenance]) -> list[list[float]]:
        return [[sources.index(p.recording) if p.recording in sources else 0, round(p.t, 4)] for p in seen]

    states: dict[str, Any] = {}
    for state in model.states.values():
        states[state.id] = {
            "parent": state.parent,
            "first_seen": round(state.provenance.t, 4),
            "relations": [list(r) for r in sorted(state.graph.relations)],
        }
        if merged or len(state.seen) > 1:
            states[state.id]["visits"] = occurrences(state.seen)
        if state.after:
            states[state.id]["after"] = sorted(state.after)
    transitions = []
    for t in model.transitions:
        diff_added = sorted(model.states[t.target].graph.relations - model.states[t.source].graph.relations)
        diff_removed = sorted(model.states[t.source].graph.relations - model.states[t.target].graph.relations)
        transitions.append(
            {
                "id": t.id,
                "from": t.source,
                "to": t.target,
                "behaviour": t.behaviour,
                "calls": [{"name": c.name, "params": dict(c.params)} for c in t.calls],
                "guard": t.guard,
                "provenance": {"recording": t.provenance.recording, "t": round(t.provenance.t, 4)},
                "added": [list(r) for r in diff_added],
                "removed": [list(r) for r in diff_removed],
                "dwell": [round(d, 4) for d in t.dwell],
            }
        )
        if merged or len(t.seen) > 1:
            transitions[-1]["seen"] = occurrences(t.seen)
    return {
        "name": model.name,
        "task": model.task,
        "robot": model.robot,
        "source": model.source,
        **({"sources": sources, "finals": list(model.final_states)} if merged else {}),
        "entities": {e.id: {"category": e.category.value, "type": e.type} for e in vocab.entities.values()},
        "relations": relation_kind,
        "variables": dict(model.variables),
        "initial": model.initial,
        "final": model.final,
        "behaviours": model.behaviours,
        "states": states,
        "transitions": transitions,
    }


class _FlowListDumper(yaml.SafeDumper):
    pass


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    # Relations ([type, a, b]), occurrences ([recording, t]) and dwell times read best on one line.
    flow = (len(data) <= 3 and all(isinstance(x, str) for x in data)) or (
        bool(data) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in data))
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowListDumper.add_representer(list, _represent_list)


def dump_policy(policy: Policy) -> str:
    doc = {"format": FORMAT, "models": [_model_to_dict(m) for m in policy.models]}
    header = (
        "# wrc-executive policy: ESEC models learned from demonstrations (see docs/policy-format.md).\n"
        "# Guards are not learned: attach them in a guards file (wrc guards check).\n"
    )
    return header + yaml.dump(doc, Dumper=_FlowListDumper, sort_keys=False, width=120, allow_unicode=True)


SCHEMA_FILE = "policy.schema.json"
"""The JSON Schema of policy files, package data of ``executive`` (``wrc schema policy``)."""


def policy_file_text(policy: Policy, path: str | os.PathLike[str]) -> str:
    """The text of a policy file at ``path``: its first line names the policy schema for an editor
    (:func:`executive.schemas.modeline`: the schema's path relative to the file, as ``wrc learn`` writes it); the rest
    is :func:`dump_policy`'s text."""
    from importlib import resources

    from executive.schemas import modeline

    return modeline(str(resources.files("executive") / SCHEMA_FILE), Path(path)) + "\n" + dump_policy(policy)


def save_policy(policy: Policy, path: str | os.PathLike[str], *, schema_line: bool = False) -> None:
    """Write atomically: the old file stays whole until the new one is complete. With ``schema_line`` the file
    starts with the line naming the policy schema (:func:`policy_file_text`); else it is :func:`dump_policy`'s text."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_text(policy_file_text(policy, target) if schema_line else dump_policy(policy), encoding="utf-8")
    os.replace(tmp, target)


# --------------------------------------------------------------------------------------------------- loading


def _get(chk: Problems, container: Mapping[str, Any], key: str, where: str, expected: str,
         kind: type | tuple[type, ...]) -> Any:
    """``container[key]`` when it is a ``kind`` (not a boolean unless asked for); otherwise a problem and None."""
    if key not in container:
        chk.add(line_of(container), f"{where}{key}", f"{expected} (the key is missing)", "nothing")
        return None
    value = container[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        chk.add(line_of(container, key), f"{where}{key}", expected, value)
        return None
    return value


def _seconds(chk: Problems, container: Mapping[str, Any], key: str, where: str) -> float:
    """An optional time in seconds (default 0); a problem unless it is a finite number."""
    value = container.get(key, 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        chk.add(line_of(container, key), f"{where}{key}", "a finite number of seconds", value)
        return 0.0
    return float(value)


_MODEL_KEYS = {"name", "task", "robot", "source", "sources", "entities", "relations", "variables", "initial", "final",
               "finals", "behaviours", "states", "transitions"}
_TRANSITION_KEYS = {"id", "from", "to", "behaviour", "calls", "guard", "provenance", "added", "removed", "dwell",
                    "seen"}


def _occurrences(chk: Problems, spec: Mapping[str, Any], key: str, where: str,
                 sources: Sequence[str]) -> tuple[Provenance, ...]:
    """``[[recording index, t], ...]`` (an optional key) as provenances."""
    raw = spec.get(key, [])
    out: list[Provenance] = []
    if not isinstance(raw, list):
        chk.add(line_of(spec, key), f"{where}{key}", "a list of [recording index, t]", raw)
        return ()
    for i, item in enumerate(raw):
        ok = (isinstance(item, list) and len(item) == 2 and isinstance(item[0], int) and not isinstance(item[0], bool)
              and 0 <= item[0] < max(1, len(sources)) and isinstance(item[1], (int, float))
              and not isinstance(item[1], bool) and math.isfinite(item[1]))
        if not ok:
            chk.add(line_of(raw, i), f"{where}{key}[{i}]",
                    f"[recording index 0..{max(1, len(sources)) - 1}, seconds]", item)
            continue
        out.append(Provenance(sources[item[0]] if sources else "", float(item[1])))
    return tuple(out)


def _dwell(chk: Problems, spec: Mapping[str, Any], where: str) -> tuple[float, ...]:
    raw = spec.get("dwell", [])
    if not isinstance(raw, list) or not all(isinstance(d, (int, float)) and not isinstance(d, bool)
                                            and math.isfinite(d) and d >= 0 for d in raw):
        chk.add(line_of(spec, "dwell"), f"{where}dwell", "a list of seconds >= 0", raw)
        return ()
    return tuple(float(d) for d in raw)


def _load_vocabulary(raw: Mapping[str, Any], where: str, chk: Problems) -> Vocabulary:
    ents = _get(chk, raw, "entities", where, "a mapping {id: {category, type}}", Mapping) or {}
    entities: dict[str, Entity] = {}
    for eid, spec in ents.items():
        w = f"{where}entities.{short(eid)}"
        if not isinstance(spec, Mapping):
            chk.add(line_of(ents, eid), w, "{category, type}", spec)
            continue
        cat = spec.get("category")
        if cat not in [c.value for c in Category]:
            chk.add(line_of(spec, "category"), f"{w}.category", "one of agent, movable, static", cat)
            continue
        etype = spec.get("type")
        if not isinstance(etype, str) or not etype:
            chk.add(line_of(spec, "type"), f"{w}.type", "a type name", etype)
            continue
        if str(eid) in entities:
            chk.add(line_of(ents, eid), w, "a unique entity id", str(eid))
            continue
        entities[str(eid)] = Entity(str(eid), Category(cat), etype)
    rels = _get(chk, raw, "relations", where, 'a mapping {type: "spatial" | "kinematic"}', Mapping) or {}
    kinds: dict[str, RelationKind] = {}
    for rname, kind in rels.items():
        if kind not in ("spatial", "kinematic"):
            chk.add(line_of(rels, rname), f"{where}relations.{short(rname)}", '"spatial" or "kinematic"', kind)
        else:
            kinds[str(rname)] = RelationKind(kind)
    return Vocabulary.build(entities.values(), kinds)


def _load_states(raw: Mapping[str, Any], where: str, source: str, vocab: Vocabulary,
                 chk: Problems, sources: Sequence[str] = ()) -> dict[str, State]:
    states: dict[str, State] = {}
    raw_states = _get(chk, raw, "states", where, "a mapping of states", Mapping) or {}
    for sid, spec in raw_states.items():
        w = f"{where}states.{short(sid)}"
        if not isinstance(spec, Mapping):
            chk.add(line_of(raw_states, sid), w, "a state mapping", spec)
            continue
        relations = []
        raw_rels = spec.get("relations", [])
        if not isinstance(raw_rels, list):
            chk.add(line_of(spec, "relations"), f"{w}.relations", "a list of [type, a, b]", raw_rels)
            continue
        for i, item in enumerate(raw_rels):
            line = line_of(raw_rels, i)
            if not (isinstance(item, list) and len(item) == 3 and all(isinstance(x, str) for x in item)):
                chk.add(line, f"{w}.relations[{i}]", "[type, entity a, entity b]", item)
                continue
            if item[0] not in vocab.relation_kinds:
                chk.add(line, f"{w}.relations[{i}][0]", "a declared relation type", item[0])
                continue
            missing = [x for x in item[1:] if x not in vocab.entities]
            if missing:
                chk.add(line, f"{w}.relations[{i}]", "declared entities", ", ".join(missing))
                continue
            if item[1] == item[2]:
                chk.add(line, f"{w}.relations[{i}]", "two different entities", item[1])
                continue
            relations.append(vocab.relation(*item))
        parent = spec.get("parent")
        if parent is not None and not isinstance(parent, str):
            chk.add(line_of(spec, "parent"), f"{w}.parent", "a state id or null", parent)
            parent = None
        t = _seconds(chk, spec, "first_seen", f"{w}.")
        if str(sid) in states:
            chk.add(line_of(raw_states, sid), w, "a unique state id", str(sid))
            continue
        first = Provenance(source, t)
        visits = _occurrences(chk, spec, "visits", f"{w}.", sources or (source,))
        after = spec.get("after", [])
        if not (isinstance(after, list) and all(isinstance(a, str) for a in after)):
            chk.add(line_of(spec, "after"), f"{w}.after", "a list of behaviour names ('' for none)", after)
            after = []
        states[str(sid)] = State(str(sid), SemanticGraph.of(relations), parent, first, visits or (first,),
                                 frozenset(after))
    for sid, state in states.items():
        if state.parent is not None and state.parent not in states:
            chk.add(line_of(raw_states, sid), f"{where}states.{short(sid)}.parent", "a declared state", state.parent)
    return states


def _load_transition(spec: Mapping[str, Any], w: str, source: str, states: Mapping[str, State],
                     seen_ids: set[str | None], chk: Problems, sources: Sequence[str] = ()) -> Transition | None:
    unknown_keys(spec, sorted(_TRANSITION_KEYS), chk, w)
    tid = _get(chk, spec, "id", w + ".", "a transition id", str)
    src = _get(chk, spec, "from", w + ".", "a state id", str)
    dst = _get(chk, spec, "to", w + ".", "a state id", str)
    if tid in seen_ids:
        chk.add(line_of(spec, "id"), f"{w}.id", "a unique transition id", tid)
    seen_ids.add(tid)
    for key, sid in (("from", src), ("to", dst)):
        if sid is not None and sid not in states:
            chk.add(line_of(spec, key), f"{w}.{key}", "a declared state", sid)
    calls: list[SkillCall] = []
    raw_calls = spec.get("calls", [])
    if not isinstance(raw_calls, list):
        chk.add(line_of(spec, "calls"), f"{w}.calls", "a list of {name, params}", raw_calls)
        raw_calls = []
    for j, call in enumerate(raw_calls):
        if not (isinstance(call, Mapping) and isinstance(call.get("name"), str)
                and isinstance(call.get("params", {}), Mapping)):
            chk.add(line_of(raw_calls, j), f"{w}.calls[{j}]", "{name: skill, params: {...}}", call)
            continue
        calls.append(SkillCall(call["name"], dict(call.get("params", {})), f"{chk.path}:{line_of(raw_calls, j)}"))
    behaviour = spec.get("behaviour")
    expected_behaviour = "+".join(c.name for c in calls) if calls else None
    if behaviour != expected_behaviour:
        chk.add(line_of(spec, "behaviour"), f"{w}.behaviour",
                f"{short(repr(expected_behaviour))} (the calls joined by '+')", behaviour)
    guard = spec.get("guard")
    if guard is not None and not isinstance(guard, str):
        chk.add(line_of(spec, "guard"), f"{w}.guard", "a guard name or null", guard)
    prov = spec.get("provenance", {})
    prov_t, prov_rec = 0.0, source
    if not isinstance(prov, Mapping):
        chk.add(line_of(spec, "provenance"), f"{w}.provenance", "a mapping {recording, t}", prov)
    else:
        prov_t = _seconds(chk, prov, "t", f"{w}.provenance.")
        prov_rec = prov.get("recording", source)
        if not isinstance(prov_rec, str):
            chk.add(line_of(prov, "recording"), f"{w}.provenance.recording", "a recording's path", prov_rec)
    dwell = _dwell(chk, spec, w + ".")
    first = Provenance(str(prov_rec), prov_t)
    seen = _occurrences(chk, spec, "seen", w + ".", sources or (source,))
    if tid is None or src is None or dst is None:
        return None
    return Transition(tid, src, dst, tuple(calls), guard, first, seen or (first,), dwell)


def _load_model(raw: Any, where: str, line: int, chk: Problems) -> ESECModel | None:
    """One model of the policy (at ``line``), or None after adding its problems to ``chk``."""
    if not isinstance(raw, Mapping):
        chk.add(line, where, "a model mapping", raw)
        return None
    n_before = len(chk)
    unknown_keys(raw, sorted(_MODEL_KEYS), chk, where.rstrip("."))
    name = _get(chk, raw, "name", where, "a model name", str)
    task = _get(chk, raw, "task", where, "the task name", str)
    robot = _get(chk, raw, "robot", where, "the robot's entity id", str)
    source = raw.get("source", "")
    if not isinstance(source, str):
        chk.add(line_of(raw, "source"), f"{where}source", "the recording's path", source)
        source = ""
    sources = raw.get("sources", [source])
    if not (isinstance(sources, list) and sources and all(isinstance(x, str) for x in sources)):
        chk.add(line_of(raw, "sources"), f"{where}sources", "a non-empty list of recording paths", sources)
        sources = [source]
    vocab = _load_vocabulary(raw, where, chk)
    variables = _get(chk, raw, "variables", where, "a mapping {name: unit}", Mapping) or {}
    if len(chk) > n_before:
        return None
    if robot not in vocab.entities:
        chk.add(line_of(raw, "robot"), f"{where}robot", "a declared entity", robot)
    states = _load_states(raw, where, source, vocab, chk, sources)
    transitions: list[Transition] = []
    raw_tr = _get(chk, raw, "transitions", where, "a list of transitions", list) or []
    seen_ids: set[str | None] = set()
    for i, spec in enumerate(raw_tr):
        w = f"{where}transitions[{i}]"
        if not isinstance(spec, Mapping):
            chk.add(line_of(raw_tr, i), w, "a transition mapping", spec)
            continue
        transition = _load_transition(spec, w, source, states, seen_ids, chk, sources)
        if transition is not None:
            transitions.append(transition)
    initial = _get(chk, raw, "initial", where, "the initial state id", str)
    final = _get(chk, raw, "final", where, "the final state id", str)
    for key, sid in (("initial", initial), ("final", final)):
        if sid is not None and sid not in states:
            chk.add(line_of(raw, key), f"{where}{key}", "a declared state", sid)
    if len(chk) > n_before:
        return None
    finals = raw.get("finals", [final])
    if not (isinstance(finals, list) and finals and all(isinstance(x, str) and x in states for x in finals)):
        chk.add(line_of(raw, "finals"), f"{where}finals", "a non-empty list of declared state ids", finals)
        return None
    return ESECModel(name, task, robot, vocab, {str(k): str(v) for k, v in variables.items()}, states,
                     transitions, initial, final, source, tuple(sources), tuple(finals))


def load_policy(path: str | os.PathLike[str]) -> Policy:
    """Read and validate a policy file; raises :class:`PolicyError` listing every problem."""
    path_str = str(path)
    raw = load_mapping(path, PolicyError, "document: expected a mapping with format and models, found {found}")
    chk = Problems(path_str, quote_strings=False)
    if raw.get("format") != FORMAT:
        chk.add(line_of(raw, "format"), "format", f'"{FORMAT}"', raw.get("format"))
    models_raw = _get(chk, raw, "models", "", "a list of models", list) or []
    models = []
    for i, m in enumerate(models_raw):
        model = _load_model(m, f"models[{i}].", line_of(models_raw, i), chk)
        if model is not None:
            models.append(model)
    if not models_raw and not len(chk):
        chk.add(line_of(raw, "models"), "models", "at least one model", [])
    chk.raise_if_any(PolicyError)
    return Policy(models, path_str)


def guard_schema(model: ESECModel, known_behaviours: Iterable[str]) -> GuardSchema:
    """What guards may speak of for this model: its variables, entity and relation types, behaviours, transitions.

    ``known_behaviours`` (the names of the skill catalogue the policy runs with, ``SkillCatalogue.names()``) may be
    named in a guard file although this policy lacks them: one guard file serves policies whose operators called
    different skills."""
    from executive.guards import GuardSchema

    return GuardSchema(
        variables=dict(model.variables),
        entity_types=model.entity_types(),
        relation_types=dict(model.vocabulary.relation_kinds),
        behaviours=set(model.behaviours),
        transitions={t.id for t in model.transitions},
        known_behaviours=frozenset(known_behaviours),
    )


def schema_from_policy(path: str | os.PathLike[str], known_behaviours: Iterable[str]) -> GuardSchema:
    """What guards may speak of for a policy file: the union over its models (a ``GuardSchema``; ``known_behaviours``
    as for :func:`guard_schema`)."""
    from executive.guards import GuardSchema

    known = tuple(known_behaviours)
    schemas = [guard_schema(m, known) for m in load_policy(path).models]
    return GuardSchema(
        variables={k: v for s in schemas for k, v in s.variables.items()},
        entity_types=set().union(*(s.entity_types for s in schemas)),
        relation_types={k: v for s in schemas for k, v in s.relation_types.items()},
        behaviours=set().union(*(s.behaviours for s in schemas)),
        transitions=set().union(*(s.transitions for s in schemas)),
        known_behaviours=frozenset().union(*(s.known_behaviours for s in schemas)),
    )
