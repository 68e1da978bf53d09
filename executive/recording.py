"""The demonstration recording format ``wrc-demo/1``: JSON Lines, read and written record by record.

See ``docs/recording-format.md``. The writer appends and flushes every record, so a crash loses at most the line
being written. The reader checks the whole file and reports every problem as ``FILE:LINE: field: expected ...,
found ...``; a truncated last line is a warning and the rest of the file is used.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, TypeGuard

from executive.problems import FileProblems, Problems, UnreadableFile, quoted, read_text
from executive.world import Category, Entity, Relation, RelationKind, Vocabulary, WorldModelError

FORMAT = "wrc-demo/1"
KNOWN_KINDS = ("header", "frame", "behaviour")
MAX_BYTES = 1024**3
"""Largest JSON Lines file read (1 GiB)."""
MAX_DEPTH = 100
"""Deepest nesting of arrays and objects in a record."""
MAX_INT_DIGITS = 19
"""Longest integer in a record (below 2**63; a longer one is a problem, not a 4300-digit ValueError)."""


class RecordingError(FileProblems):
    """A recording that cannot be used."""

    what = "recording"


@dataclass(frozen=True)
class Header:
    task: str
    robot: str
    vocabulary: Vocabulary
    variables: Mapping[str, str]
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Frame:
    """The whole relation set at instant ``t``; ``observed`` lists the entities in view, when given."""

    t: float
    relations: frozenset[Relation]
    variables: Mapping[str, Any]
    line: int
    observed: frozenset[str] | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class BehaviourCall:
    """A robot behaviour call starting at ``t``; ``agent`` is the robot that made it (None: the header's robot)."""

    t: float
    name: str
    params: Mapping[str, Any]
    line: int
    extra: Mapping[str, Any] = field(default_factory=dict)
    agent: str | None = None

    def made_by(self, robot: str, default: str) -> bool:
        """Whether ``robot`` made this call (a call naming no agent is the header's robot's, ``default``)."""
        return (self.agent or default) == robot


@dataclass(frozen=True)
class Recording:
    path: str
    header: Header
    frames: list[Frame]
    behaviours: list[BehaviourCall]
    others: list[dict[str, Any]]
    """Records of other kinds (an episode outcome, notes), kept as read."""
    warnings: list[str]


# --------------------------------------------------------------------------------------------------- writing


class RecordingWriter:
    """Appends records to a recording, flushing each one.

    >>> with RecordingWriter(path, task="demo", robot="robot", entities=[...], relations={"contact": "spatial"},
    ...                      variables={"distance": "m"}) as rec:
    ...     rec.frame(0.0, [("contact", "a", "b")], {"distance": 1.2})
    ...     rec.behaviour(0.5, "grasp", {})
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        task: str,
        robot: str,
        entities: Iterable[Entity],
        relations: Mapping[str, str | RelationKind],
        variables: Mapping[str, str],
        sink: Callable[[Mapping[str, Any]], None] | None = None,
        **extra: Any,
    ) -> None:
        """``sink``: also called with every record as it is written (a live viewer); ``extra``: header fields."""
        self.path = Path(path)
        self.sink = sink
        self.vocabulary = Vocabulary.build(entities, relations)
        if robot not in self.vocabulary.entities:
            raise WorldModelError(f"robot {robot!r} is not among the declared entities")
        self._variables = dict(variables)
        self._last_t = -math.inf
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[str] | None = open(self.path, "w", encoding="utf-8")
        header = {
            "kind": "header",
            "format": FORMAT,
            "task": task,
            "robot": robot,
            "entities": [
                {"id": e.id, "category": e.category.value, "type": e.type} for e in self.vocabulary.entities.values()
            ],
            "relations": {name: kind.value for name, kind in self.vocabulary.relation_kinds.items()},
            "variables": self._variables,
            **extra,
        }
        self._write(header)

    def frame(
        self,
        t: float,
        relations: Iterable[tuple[str, str, str]],
        variables: Mapping[str, Any] | None = None,
        *,
        observed: Iterable[str] | None = None,
        **extra: Any,
    ) -> None:
        rels = sorted({self.vocabulary.relation(r, a, b) for r, a, b in relations})
        record: dict[str, Any] = {"kind": "frame", "t": self._time(t), "relations": [list(r) for r in rels]}
        record["variables"] = dict(variables or {})
        if observed is not None:
            record["observed"] = sorted(observed)
        record.update(extra)
        self._write(record)

    def behaviour(self, t: float, name: str, params: Mapping[str, Any] | None = None, *, agent: str | None = None,
                  **extra: Any) -> None:
        """A behaviour call; ``agent``: the robot making it, when it is not the header's ``robot`` (a recording of
        several robots names each call's)."""
        if agent is not None and agent not in self.vocabulary.entities:
            raise WorldModelError(f"agent {agent!r} is not among the declared entities")
        record: dict[str, Any] = {"kind": "behaviour", "t": self._time(t), "name": name, "params": dict(params or {})}
        if agent is not None:
            record["agent"] = agent
        self._write({**record, **extra})

    def record(self, kind: str, t: float, **fields: Any) -> None:
        """Any other record (e.g. ``outcome``); kept by readers as it is."""
        if kind in KNOWN_KINDS:
            raise ValueError(f"use the dedicated method for {kind!r} records")
        self._write({"kind": kind, "t": self._time(t), **fields})

    def _time(self, t: float) -> float:
        t = float(t)
        if not math.isfinite(t) or t < self._last_t:
            raise ValueError(f"record time {t} goes backwards (last was {self._last_t})")
        self._last_t = t
        return round(t, 6)

    def _write(self, record: Mapping[str, Any]) -> None:
        if self._file is None:
            raise ValueError(f"recording {self.path} is closed")
        self._file.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._file.flush()
        if self.sink is not None:
            self.sink(record)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --------------------------------------------------------------------------------------------------- reading


class _TooLong(ValueError):
    """An integer in a JSON record with more than :data:`MAX_INT_DIGITS` digits."""


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooLong(f"an integer of {len(text.lstrip('-'))} digits")
    return int(text)


def _depth(value: Any) -> int:
    """How deep arrays and objects nest in ``value`` (without recursion)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list)):
            deepest = max(deepest, depth)
            stack.extend((child, depth + 1) for child in (item.values() if isinstance(item, dict) else item))
    return deepest


def _parse_line(raw_line: str) -> Any:
    """One JSON value, its integers and nesting bounded; raises ``ValueError`` saying what is wrong."""
    try:
        value = json.loads(raw_line, parse_int=_bounded_int)
    except RecursionError:
        raise ValueError(f"arrays and objects nested deeper than {MAX_DEPTH} levels") from None
    if raw_line.count("[") + raw_line.count("{") > MAX_DEPTH and _depth(value) > MAX_DEPTH:
        raise ValueError(f"arrays and objects nested deeper than {MAX_DEPTH} levels")
    return value


def _is_number(value: Any) -> TypeGuard[int | float]:
    """A finite number (not a boolean) a float can hold."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return abs(value) < 2**63
    return isinstance(value, float) and math.isfinite(value)


def json_records(text: str, problems: Problems, warnings: list[str],
                 interrupted: str = "the recording was interrupted",
                 what: str = "file") -> Iterator[tuple[int, dict[str, Any], str]]:
    """The JSON Lines records of ``text`` as (line number, record, kind). Bad lines are reported to ``problems``
    and skipped; a truncated last line (an interrupted writer) is a warning. A text whose first line is not JSON
    at all (a YAML file given for a recording: it does not start with ``{``) is one problem, ``not a JSON Lines WHAT``, and no records."""
    lines = text.split("\n")
    truncated_last = not text.endswith("\n")
    first = True
    for number, raw_line in enumerate(lines, start=1):
        if not raw_line.strip():
            continue
        first, was_first = False, first
        try:
            rec = _parse_line(raw_line)
        except json.JSONDecodeError as err:
            if number == len(lines) and truncated_last:
                warnings.append(f"{problems.path}:{number}: truncated last line ignored ({interrupted})")
                continue
            if was_first and not raw_line.lstrip().startswith("{"):
                problems.note(number, f"not a JSON Lines {what}: its first line is {quoted(raw_line.strip(), 60)}; "
                                      "expected one JSON object a line, the first its header")
                return
            problems.add(number, "line", "one JSON object", f"invalid JSON ({err.msg} at column {err.colno})")
            continue
        except ValueError as err:
            problems.add(number, "line", "one JSON object", f"unusable JSON ({err})")
            continue
        if not isinstance(rec, dict):
            problems.add(number, "line", "a JSON object", rec)
            continue
        kind = rec.get("kind")
        if not isinstance(kind, str):
            problems.add(number, "kind", "a string naming the record kind", kind)
            continue
        yield number, rec, kind


class TimedRecords:
    """The frame both JSON Lines formats share: read the file, check that a single header comes first (parsed by
    ``parse_header``), then yield ``(line, record, kind, t)`` for every later record whose time ``t`` is a number,
    reporting time going backwards among the records of one kind (ticks, frames, events). :meth:`finish` raises ``error`` listing every problem."""

    def __init__(self, path: str | os.PathLike[str], error: type[FileProblems], *, header_kind: str,
                 header_name: str, parse_header: Callable[[dict[str, Any], int, Problems], Any],
                 interrupted: str) -> None:
        self.path = str(path)
        self.error = error
        self.problems = Problems(self.path)
        self.warnings: list[str] = []
        self.header: Any = None
        self._header_kind, self._header_name = header_kind, header_name
        self._parse_header, self._interrupted = parse_header, interrupted
        try:
            self._text = read_text(path, max_bytes=MAX_BYTES)
        except UnreadableFile as err:
            raise error(self.path, [err.problem]) from err

    def __iter__(self) -> Iterator[tuple[int, dict[str, Any], str, float]]:
        problems = self.problems
        header_seen = False
        last_t: dict[str, float] = {}  # per record kind: an event carries its observation's time, which can be
        # up to a camera period before the tick record written just before it
        for number, rec, kind in json_records(self._text, problems, self.warnings, self._interrupted,
                                              self.error.what):
            if not header_seen:
                header_seen = True
                if kind != self._header_kind:
                    problems.add(number, "kind", f'"{self._header_kind}" on the first record', kind)
                    break
                self.header = self._parse_header(rec, number, problems)
                if self.header is None:
                    break
                continue
            if kind == self._header_kind:
                problems.add(number, "kind", f"a single {self._header_name}, on the first line", kind)
                continue
            t = rec.get("t")
            if not _is_number(t):
                problems.add(number, "t", "a finite number of seconds", t)
                continue
            last = last_t.get(kind, -math.inf)
            if t < last:
                problems.add(number, "t", f"time not going backwards (>= {last})", t)
            last_t[kind] = max(last, float(t))
            yield number, rec, kind, float(t)
        if not header_seen and not problems.items:
            expected = "a header record" if self._header_kind == "header" else f"a {self._header_name}"
            problems.note(1, f"kind: expected {expected} first, found an empty file")

    def finish(self) -> None:
        self.problems.raise_if_any(self.error)


def _parse_header(rec: dict[str, Any], line: int, problems: Problems) -> Header | None:
    ok = True
    if rec.get("format") != FORMAT:
        problems.add(line, "format", f'"{FORMAT}"', rec.get("format"))
        ok = False
    for key in ("task", "robot"):
        if not isinstance(rec.get(key), str) or not rec.get(key):
            problems.add(line, key, "a non-empty string", rec.get(key))
            ok = False
    entities: list[Entity] = []
    raw_entities = rec.get("entities")
    if not isinstance(raw_entities, list) or not raw_entities:
        problems.add(line, "entities", "a non-empty list of {id, category, type}", raw_entities)
        ok = False
        raw_entities = []
    seen: set[str] = set()
    for i, item in enumerate(raw_entities):
        where = f"entities[{i}]"
        if not isinstance(item, dict):
            problems.add(line, where, "an object {id, category, type}", item)
            ok = False
            continue
        eid, cat, etype = item.get("id"), item.get("category"), item.get("type")
        if not isinstance(eid, str) or not eid:
            problems.add(line, f"{where}.id", "a non-empty string", eid)
            ok = False
            continue
        if eid in seen:
            problems.add(line, f"{where}.id", "a unique entity id", eid)
            ok = False
        seen.add(eid)
        if cat not in [c.value for c in Category]:
            problems.add(line, f"{where}.category", "one of agent, movable, static", cat)
            ok = False
            continue
        if not isinstance(etype, str) or not etype:
            problems.add(line, f"{where}.type", "a non-empty string", etype)
            ok = False
            continue
        entities.append(Entity(eid, Category(cat), etype))
    kinds: dict[str, RelationKind] = {}
    raw_rel = rec.get("relations")
    if not isinstance(raw_rel, dict) or not raw_rel:
        problems.add(line, "relations", 'an object {relation type: "spatial" | "kinematic"}', raw_rel)
        ok = False
        raw_rel = {}
    for name, kind in raw_rel.items():
        if kind not in ("spatial", "kinematic"):
            problems.add(line, f"relations.{name}", '"spatial" or "kinematic"', kind)
            ok = False
        else:
            kinds[name] = RelationKind(kind)
    variables = rec.get("variables", {})
    if not isinstance(variables, dict) or not all(isinstance(v, str) for v in variables.values()):
        problems.add(line, "variables", "an object {name: unit string}", variables)
        ok = False
        variables = {}
    if ok and rec["robot"] not in seen:
        problems.add(line, "robot", "the id of a declared entity", rec["robot"])
        ok = False
    if not ok:
        return None
    extra = {k: v for k, v in rec.items() if k not in ("kind", "format", "task", "robot", "entities", "relations",
                                                        "variables")}
    return Header(rec["task"], rec["robot"], Vocabulary.build(entities, kinds), dict(variables), extra)


def _parse_relations(
    raw: Any, line: int, header: Header, problems: Problems, fieldname: str = "relations"
) -> frozenset[Relation] | None:
    if not isinstance(raw, list):
        problems.add(line, fieldname, "a list of [type, entity a, entity b]", raw)
        return None
    vocab = header.vocabulary
    out: set[Relation] = set()
    ok = True
    for i, item in enumerate(raw):
        where = f"{fieldname}[{i}]"
        if not (isinstance(item, list) and len(item) == 3 and all(isinstance(x, str) for x in item)):
            problems.add(line, where, "[type, entity a, entity b] as three strings", item)
            ok = False
            continue
        rtype, a, b = item
        if rtype not in vocab.relation_kinds:
            problems.add(line, f"{where}[0]", f"a relation type declared in the header ({', '.join(sorted(vocab.relation_kinds))})", rtype)
            ok = False
            continue
        bad = False
        for pos, end in ((1, a), (2, b)):
            if end not in vocab.entities:
                problems.add(line, f"{where}[{pos}]", "an entity declared in the header", end)
                bad = True
        if not bad and a == b:
            problems.add(line, where, "two different entities", item)
            bad = True
        if bad:
            ok = False
            continue
        out.add(vocab.relation(rtype, a, b))
    return frozenset(out) if ok else None


def read_recording(path: str | os.PathLike[str]) -> Recording:
    """Read and check a whole recording; raises :class:`RecordingError` listing every problem."""
    reader = TimedRecords(path, RecordingError, header_kind="header", header_name="header",
                          parse_header=_parse_header, interrupted="the recording was interrupted")
    problems = reader.problems
    frames: list[Frame] = []
    behaviours: list[BehaviourCall] = []
    others: list[dict[str, Any]] = []
    for number, rec, kind, t in reader:
        header: Header = reader.header
        if kind == "frame":
            relations = _parse_relations(rec.get("relations"), number, header, problems)
            variables = rec.get("variables", {})
            if not isinstance(variables, dict):
                problems.add(number, "variables", "an object {name: value}", variables)
                variables = {}
            for name in variables:
                if name not in header.variables:
                    problems.add(number, f"variables.{name}", "a variable declared in the header", name)
            observed = rec.get("observed")
            observed_set: frozenset[str] | None = None
            if observed is not None:
                if not isinstance(observed, list) or not all(isinstance(x, str) for x in observed):
                    problems.add(number, "observed", "a list of entity ids", observed)
                else:
                    unknown = [x for x in observed if x not in header.vocabulary.entities]
                    for x in unknown:
                        problems.add(number, "observed", "entities declared in the header", x)
                    observed_set = frozenset(observed)
            if relations is not None:
                extra = {k: v for k, v in rec.items() if k not in ("kind", "t", "relations", "variables", "observed")}
                frames.append(Frame(t, relations, variables, number, observed_set, extra))
        elif kind == "behaviour":
            name, params = rec.get("name"), rec.get("params", {})
            if not isinstance(name, str) or not name:
                problems.add(number, "name", "a non-empty skill name", name)
                continue
            if not isinstance(params, dict):
                problems.add(number, "params", "an object", params)
                continue
            agent = rec.get("agent")
            if agent is not None and not (isinstance(agent, str)
                                          and agent in header.vocabulary.entities
                                          and header.vocabulary.entities[agent].category.value == "agent"):
                problems.add(number, "agent", "the id of an agent declared in the header", agent)
                continue
            extra = {k: v for k, v in rec.items() if k not in ("kind", "t", "name", "params", "agent")}
            behaviours.append(BehaviourCall(t, name, params, number, extra, agent))
        else:
            others.append(rec)
    reader.finish()
    return Recording(reader.path, reader.header, frames, behaviours, others, reader.warnings)
