"""Experiment configs (``wrc experiment CONFIG.yaml``): what to demonstrate, which policies to learn, what to run.

A config is data (``docs/experiments.md``). :func:`load_config` checks the whole file before anything runs and
reports every problem as ``FILE:LINE: field: expected ..., found ...``; :func:`plan` expands it into jobs with
every seed fixed by the config, so the same config always gives the same episodes.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.problems import FileProblems, Problems, brief_repr, close_names, unknown_key
from executive.yamlfile import line_of, load_mapping
from sim.taskplugin import TaskInfo, TaskPlugin, plugin_for, plugins

TOP_KEYS = ("name", "description", "task", "guards", "perception", "representative", "limits", "robot",
            "demonstrations", "policies", "evaluations", "corrections")
LIMIT_KEYS = ("wall_seconds", "idle_stop", "keep_runlogs")
DEMO_KEYS = ("subjects", "seeds", "strategy", "plain", "panels", "camera", "noise", "overrides", "faults")
POLICY_KEYS = ("each", "merged", "files")
EVAL_KEYS = ("name", "policies", "subjects", "trials", "seeds", "seed_start", "seed_offset", "attempts", "strategy",
             "plain", "panels", "camera", "noise", "intruder", "faults", "overrides", "tick_hz", "robot")
CORRECTION_KEYS = ("policy", "operator", "takeover_after", "rounds")
ROUND_KEYS = tuple(k for k in EVAL_KEYS if k not in ("name", "policies", "attempts"))
"""The keys of a correction round: an evaluation set's, less its name (``correction_round_R``), its policies (the
round's policy) and attempts (a round's episodes are first attempts; a failed one is run again under takeover)."""
OPERATORS = ("scripted",)
"""The operators an experiment's correction rounds take (an interactive one needs a person at every episode)."""
TAKEOVER_AFTER = 10.0
"""Seconds stuck before the operator takes over, when ``corrections.takeover_after`` is not given: the default of
``wrc run --takeover`` (``sim.panel_installation.takeover.DEFAULT_AFTER``)."""
ROUND_SET = "correction_round_{}"
"""The set name of correction round R's episodes (their ``set`` in ``episodes.jsonl``)."""
TASK_KEYS = ("strategy", "plain", "panels", "camera", "noise", "intruder", "faults", "overrides", "robot")
"""Evaluation keys a task takes only if its plugin says so (``TaskInfo.evaluation_keys``): a worker's strategy and
variety, panels, cameras, faults, the robot override."""
ROBOT_KEYS = ("stop_limits_scale",)
"""An experiment's robot override (``robot:`` at the top, or per evaluation set)."""
ANY_TASK = TaskInfo(tick_hz=30.0, demonstrations=True, subjects=True, evaluation_keys=frozenset(TASK_KEYS),
                    robot_override=True, takeover=True)
"""What is assumed of a task that could not be loaded (its problem is reported): everything, so that one bad task
name does not cascade into a problem for every key that depends on it."""
INTRUDER_KEYS = ("during", "for", "delay", "route")
FAULT_KEYS = ("kind", "during", "after", "for")
CAMERAS = ("segmentation", "frustum", "raycast")
REPRESENTATIVE = ("first_feasible", "most_successful")
KEEP_RUNLOGS = ("all", "failures", "none")
ATTEMPT_SEED_STEP = 1000
"""Attempt k of an episode runs at its seed + k * 1000 (a new draw of the same subject's randomness)."""
MAX_PANELS = 4


class ConfigError(FileProblems):
    """A config with problems; ``problems`` holds one ``FILE:LINE: field: ...`` problem each."""

    what = "the experiment config"


@dataclass(frozen=True)
class Noise:
    miss: float = 0.0
    false: float = 0.0


@dataclass(frozen=True)
class DemoSpec:
    """One demonstration: a subject recorded with the scripted operator."""

    id: str
    subject: int
    seed: int
    strategy: str | None
    plain: bool
    panels: int
    camera: str | None
    noise: Noise
    overrides: Mapping[str, Any]
    faults: tuple[Mapping[str, Any], ...] = ()
    """What the world injects while it is recorded (``sim.faults``): a recovery demonstration."""


@dataclass(frozen=True)
class EvalSet:
    """A set of evaluation episodes (subjects are expanded against each of its policies at plan time)."""

    name: str
    policies: str | tuple[str, ...]
    """``each``, ``representative``, ``all`` or explicit policy ids."""
    subjects: tuple[int, ...] | None
    """None: each policy's own demonstrator."""
    seeds: tuple[int, ...] | None
    seed_start: int | None
    seed_offset: int | None
    attempts: int
    strategies: tuple[str | None, ...]
    plain: bool
    panels: int
    camera: str | None
    noise: Noise
    intruder: Mapping[str, Any] | None
    overrides: Mapping[str, Any]
    tick_hz: float
    line: int = 0
    faults: tuple[Mapping[str, Any], ...] = ()
    """What the world injects (``sim.faults``): kind, during, after, seconds."""
    robot: Mapping[str, Any] | None = None
    """The robot override of this set (``{stop_limits_scale: K}``: every stop limit K times its motion limit), the
    config's top-level ``robot:`` unless the set has its own; None: the robot as described."""


@dataclass(frozen=True)
class Corrections:
    """The correction loop (``corrections:``): round R evaluates policy R on its own new subjects, the failures
    are run again with the operator taking over when the executive is stuck, and policy R + 1 is learned from the
    starting policy's demonstrations plus every correction so far. The last round is evaluated, not corrected."""

    policy: str
    """The merged policy (of ``policies.merged``) round 0 evaluates."""
    operator: str
    """Who takes over (``scripted``)."""
    takeover_after: float
    """Seconds stuck before the operator takes over."""
    rounds: tuple[EvalSet, ...]
    """The episodes of each round (set ``correction_round_R``, policy ``POLICY_rR``; first attempts only)."""

    def policy_of(self, round_index: int) -> str:
        """The name of round R's policy: ``POLICY_rR``."""
        return f"{self.policy}_r{round_index}"


@dataclass(frozen=True)
class Config:
    path: str
    name: str
    description: str
    task: str
    guards: str | None
    """A guard file path (``shipped`` resolves to the shipped one), or None for no guards."""
    perception: str | None
    representative: str
    wall_seconds: float
    idle_stop: float | None
    keep_runlogs: str
    demonstrations: tuple[DemoSpec, ...]
    each: bool
    merged: Mapping[str, tuple[str, ...]]
    files: Mapping[str, str | Mapping[str, str]]
    """Policies given as files (NAME -> path): evaluated as they are, nothing learned. For a task of several
    robots (a team: ``TaskInfo.agents``) each is a mapping AGENT -> path, one policy per robot."""
    evaluations: tuple[EvalSet, ...]
    hash: str = ""
    raw: Mapping[str, Any] = field(default_factory=dict)
    scene: str = ""
    """The task plugin that builds the task's world (``sim.taskplugin``; the task file's ``scene``)."""
    corrections: Corrections | None = None
    """The correction loop, run after the evaluations (None: the config has none)."""

    def policy_ids(self) -> list[str]:
        """Every policy the config makes, in order: one per demonstration (when ``each``), then the merged ones."""
        return ([d.id for d in self.demonstrations] if self.each else []) + list(self.merged) + list(self.files)

    def episode_sets(self) -> tuple[EvalSet, ...]:
        """Every set of evaluation episodes: the evaluations, then the correction rounds' (``correction_round_R``)."""
        return self.evaluations + (self.corrections.rounds if self.corrections is not None else ())

    def demo(self, demo_id: str) -> DemoSpec:
        return next(d for d in self.demonstrations if d.id == demo_id)


def demo_id(subject: int, seed: int) -> str:
    return f"s{subject:02d}_seed{seed}"


# ------------------------------------------------------------------------------------------------ checking


class _Checker:
    """Checks the values of a config, each found at ``container[key]``, adding what is wrong to ``problems``."""

    def __init__(self, path: str, top: Any = None) -> None:
        self.path = path
        self.problems = Problems(path)
        self.info = ANY_TASK
        """What the config's task checks of its keys (set once the task is known)."""
        self.top_line = line_of(top) or 1
        """The line a problem of a value that has no line of its own is reported at (the top mapping's)."""
        self._misspelt: dict[tuple[int, str], Any] = {}
        """(id of a mapping, a key it takes) -> the unknown key of that mapping close to it (reported once, as
        unknown: the key it stands for is not reported missing too)."""

    def line(self, container: Any, key: Any) -> int:
        """The line of ``container[key]`` (or of the container), else the top mapping's: never 0."""
        return line_of(container, key) or line_of(container) or self.top_line

    def add(self, container: Any, key: Any, where: str, expected: str, found: Any, why: str = "") -> None:
        """``FILE:LINE: where: expected ..., found REPR`` (``: why`` after it, when given)."""
        self.say(container, key, where, f"expected {expected}, found {brief_repr(found)}" + (f": {why}" if why else ""))

    def say(self, container: Any, key: Any, where: str, message: str) -> None:
        """``FILE:LINE: where: message``."""
        self.problems.problem(self.line(container, key), None, where, message)

    def failed(self, container: Any, key: Any, where: str, err: Exception) -> None:
        """The problems of a file or name the config names (a task, a strategy), each said whole: a problem of that
        file as ``FILE:LINE: where: OTHER:L: ...``, any other error as its message."""
        problems = err.problems if isinstance(err, FileProblems) else []
        if not problems:
            for text in str(err).splitlines() or [type(err).__name__]:
                self.say(container, key, where, text)
            return
        for problem in problems:
            elsewhere = problem.path and os.path.abspath(problem.path) != os.path.abspath(self.path)
            self.say(container, key, where, str(problem) if elsewhere else problem.text)

    def keys(self, data: Mapping[str, Any], known: Sequence[str], where: str) -> None:
        """Each key of ``data`` not one of ``known``: unknown, with the close known names; a key it is close to is
        then not said to be missing (:meth:`misspelt`)."""
        for key in data:
            if key not in known:
                self.say(data, key, where.rstrip("."), unknown_key(key, known, given=data))
                for close in close_names(key, [k for k in known if k not in data]):
                    self._misspelt.setdefault((id(data), close), key)

    def misspelt(self, data: Any, key: str) -> bool:
        """Whether ``data`` has an unknown key close to ``key`` (already reported: ``key`` is not said missing)."""
        return (id(data), key) in self._misspelt

    def mapping(self, container: Any, key: Any, where: str, value: Any) -> Mapping[str, Any] | None:
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            self.add(container, key, where, "a mapping", value)
            return None
        return value

    def integer(self, container: Any, key: Any, where: str, value: Any, low: int | None = None,
                high: int | None = None) -> int | None:
        ok = isinstance(value, int) and not isinstance(value, bool)
        if ok and ((low is not None and value < low) or (high is not None and value > high)):
            ok = False
        if not ok:
            bounds = (f" in {low}..{high}" if high is not None else f" >= {low}") if low is not None else ""
            self.add(container, key, where, f"an integer{bounds}", value)
            return None
        return int(value)

    def number(self, container: Any, key: Any, where: str, value: Any, low: float = 0.0,
               high: float | None = None) -> float | None:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value == value
        if ok and (value < low or (high is not None and value > high)):
            ok = False
        if not ok:
            bounds = f" in [{low}, {high}]" if high is not None else f" >= {low}"
            self.add(container, key, where, f"a number{bounds}", value)
            return None
        return float(value)

    def boolean(self, container: Any, key: Any, where: str, value: Any) -> bool:
        if not isinstance(value, bool):
            self.add(container, key, where, "true or false", value)
            return False
        return value

    def choice(self, container: Any, key: Any, where: str, value: Any, choices: Sequence[str]) -> str | None:
        if value not in choices:
            self.add(container, key, where, f"one of {', '.join(choices)}", value)
            return None
        return str(value)

    def subjects(self, container: Any, key: Any, where: str, value: Any) -> tuple[int, ...] | None:
        """``A..B`` (inclusive), one index, or a list of indices."""
        expected = "a range 'A..B', a subject index or a list of indices"
        if isinstance(value, str) and ".." in value:
            lo, _, hi = value.partition("..")
            if lo.strip().isdigit() and hi.strip().isdigit() and int(lo) <= int(hi) and int(hi) - int(lo) < 100_000:
                return tuple(range(int(lo), int(hi) + 1))
            self.add(container, key, where, expected, value)
            return None
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value:
            return (value,)
        if isinstance(value, list) and value and all(isinstance(v, int) and not isinstance(v, bool) and v >= 0
                                                     for v in value):
            return tuple(value)
        self.add(container, key, where, expected, value)
        return None

    def seeds(self, container: Any, key: Any, where: str, value: Any) -> tuple[int, ...] | None:
        if isinstance(value, int) and not isinstance(value, bool):
            return (value,)
        if isinstance(value, list) and value and all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            return tuple(value)
        self.add(container, key, where, "a seed or a non-empty list of integer seeds", value)
        return None

    def noise(self, container: Any, key: Any, where: str, value: Any) -> Noise:
        data = self.mapping(container, key, where, value)
        if not data:
            return Noise()
        # (not "false": YAML reads a bare false key as the boolean)
        self.keys(data, ("miss", "false_contact"), f"{where}.")
        miss = self.number(data, "miss", f"{where}.miss", data.get("miss", 0.0), 0.0, 1.0)
        false = self.number(data, "false_contact", f"{where}.false_contact", data.get("false_contact", 0.0), 0.0,
                            1.0)
        return Noise(miss or 0.0, false or 0.0)

    def strategy(self, container: Any, key: Any, where: str, value: Any, base: Path) -> str | None:
        """A shipped strategy name or a path (relative to the config's folder); checked by the task's loader
        (``TaskInfo.check_strategy``), which names every problem."""
        if value is None:
            return None
        if not isinstance(value, str) or not value:
            self.add(container, key, where, "a shipped strategy name or a path to a strategy YAML", value)
            return None
        resolved = value
        if value.endswith((".yaml", ".yml")):
            candidate = Path(value) if Path(value).is_absolute() else base / value
            resolved = str(candidate)
        try:
            if self.info.check_strategy is not None:
                self.info.check_strategy(resolved)
        except ValueError as err:
            self.failed(container, key, where, err)
            return None
        return resolved

    def path_or(self, container: Any, key: Any, where: str, value: Any, base: Path,
                words: Sequence[str]) -> str | None:
        if value in words:
            return str(value)
        if not isinstance(value, str) or not value:
            self.add(container, key, where, f"{' or '.join(words)} or a file path", value)
            return None
        candidate = Path(value) if Path(value).is_absolute() else base / value
        if not candidate.is_file():
            self.add(container, key, where, f"{' or '.join(words)} or an existing file", value)
            return None
        return str(candidate)


def _subject_overrides(chk: _Checker, container: Any, key: str, where: str, value: Any) -> Mapping[str, Any]:
    data = chk.mapping(container, key, where, value)
    if not data:
        return {}
    try:
        if chk.info.check_overrides is not None:
            chk.info.check_overrides(dict(data))
    except (TypeError, ValueError) as err:
        chk.say(container, key, where, f"expected parameters of a worker subject: {err}")
        return {}
    return dict(data)


def _intruder(chk: _Checker, container: Any, key: str, where: str, value: Any) -> Mapping[str, Any] | None:
    if value is None:
        return None
    data = chk.mapping(container, key, where, value)
    if data is None:
        return None
    chk.keys(data, INTRUDER_KEYS, f"{where}.")
    out: dict[str, Any] = {}
    during = data.get("during")
    if not isinstance(during, str) or not during:
        chk.add(data, "during", f"{where}.during", "a robot behaviour name (e.g. position)", during)
    else:
        out["intrude_during"] = during
    for name, attr in (("for", "intrude_for"), ("delay", "intrude_delay")):
        if name in data:
            v = chk.number(data, name, f"{where}.{name}", data[name], 0.0)
            if v is not None:
                out[attr] = v
    if "route" in data:
        route = data["route"]
        if not isinstance(route, list) or not route or not all(isinstance(r, str) for r in route):
            chk.add(data, "route", f"{where}.route", "a non-empty list of task places", route)
        else:
            out["intrude_route"] = tuple(route)
    return out


def _faults(chk: _Checker, container: Any, key: str, where: str, value: Any) -> tuple[Mapping[str, Any], ...]:
    from sim.faults import KINDS

    if value is None:
        return ()
    if not isinstance(value, list):
        chk.add(container, key, where, "a list of faults ({kind, during, after, for})", value)
        return ()
    out = []
    for i, item in enumerate(value):
        at = f"{where}[{i}]"
        data = chk.mapping(value, i, at, item)
        if data is None:
            continue
        chk.keys(data, FAULT_KEYS, f"{at}.")
        kinds = KINDS if chk.info.fault_kinds is None else tuple(k for k in KINDS if k in chk.info.fault_kinds)
        kind = chk.choice(data, "kind", f"{at}.kind", data.get("kind"), kinds)
        during = data.get("during")
        if not isinstance(during, str) or not during:
            chk.add(data, "during", f"{at}.during", "a robot behaviour name (e.g. position)", during)
            continue
        after = chk.number(data, "after", f"{at}.after", data.get("after", 0.5), 0.0)
        seconds = chk.number(data, "for", f"{at}.for", data.get("for", 1.0), 0.0)
        if kind is not None and after is not None and seconds is not None:
            out.append({"kind": kind, "during": during, "after": after, "seconds": seconds})
    return tuple(out)


def _robot(chk: _Checker, container: Any, key: str, where: str, value: Any) -> Mapping[str, Any] | None:
    """A robot override ``{stop_limits_scale: K}``: K >= 1, and the stop limits it makes within the robot's
    braking bounds (``robot_models.braking``; the problem names the joint, its limit and the bound)."""
    data = chk.mapping(container, key, where, value)
    if not data:
        return None
    chk.keys(data, ROBOT_KEYS, f"{where}.")
    if "stop_limits_scale" not in data and chk.misspelt(data, "stop_limits_scale"):
        return None
    if "stop_limits_scale" not in data:
        chk.add(data, None, f"{where}.stop_limits_scale", "this key (the stop limits as a multiple of the motion "
                "limits)", None)
        return None
    scale = chk.number(data, "stop_limits_scale", f"{where}.stop_limits_scale", data["stop_limits_scale"], 1.0)
    if scale is None:
        return None
    from robot_models.model import RobotModelError, load

    try:
        if chk.info.robot:
            load(chk.info.robot, stop_scale=scale)
    except (RobotModelError, ValueError) as err:
        found = err.problems if isinstance(err, FileProblems) else []
        first = str(found[0]) if found else str(err).splitlines()[0]
        if len(found) > 1:
            first += f" (and {len(found) - 1} more of the robot's limits)"
        chk.add(data, "stop_limits_scale", f"{where}.stop_limits_scale",
                "a scale whose stop limits are within the robot's braking bounds (`wrc robot check`)",
                scale, first)
        return None
    return {"stop_limits_scale": scale}


def _demonstrations(chk: _Checker, data: Any, base: Path) -> list[DemoSpec]:
    if not isinstance(data, list) or not data:
        chk.add(data, None, "demonstrations", "a non-empty list of demonstration groups", data)
        return []
    out: list[DemoSpec] = []
    seen: set[str] = set()
    for i, group in enumerate(data):
        where = f"demonstrations[{i}]"
        if not isinstance(group, Mapping):
            chk.add(data, i, where, "a mapping with subjects and seeds", group)
            continue
        chk.keys(group, DEMO_KEYS, f"{where}.")
        subjects = chk.subjects(group, "subjects", f"{where}.subjects", group.get("subjects"))
        seeds = chk.seeds(group, "seeds", f"{where}.seeds", group.get("seeds"))
        strategy = chk.strategy(group, "strategy", f"{where}.strategy", group.get("strategy"), base)
        plain = chk.boolean(group, "plain", f"{where}.plain", group.get("plain", False))
        panels = chk.integer(group, "panels", f"{where}.panels", group.get("panels", 1), 1, MAX_PANELS) or 1
        camera = chk.choice(group, "camera", f"{where}.camera", group.get("camera", "segmentation"), CAMERAS)
        noise = chk.noise(group, "noise", f"{where}.noise", group.get("noise"))
        overrides = _subject_overrides(chk, group, "overrides", f"{where}.overrides", group.get("overrides"))
        faults = _faults(chk, group, "faults", f"{where}.faults", group.get("faults"))
        for subject in subjects or ():
            for seed in seeds or ():
                ident = demo_id(subject, seed)
                if ident in seen:
                    chk.add(group, "subjects", f"{where}", "each (subject, seed) demonstrated once", ident)
                    continue
                seen.add(ident)
                out.append(DemoSpec(ident, subject, seed, strategy, plain, panels, camera, noise, overrides, faults))
    return out


def _evaluation(chk: _Checker, data: Any, i: int, base: Path, policy_ids: Sequence[str], scene: str,
                info: TaskInfo, robot: Mapping[str, Any] | None = None) -> EvalSet | None:
    where = f"evaluations[{i}]"
    if not isinstance(data, Mapping):
        chk.add(data, None, where, "a mapping", data)
        return None
    name = data.get("name")
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        chk.add(data, "name", f"{where}.name", "a name of letters, digits, '_' or '-'", name)
        name = f"set{i}"
    where = f"evaluations.{name}"
    raw_policies = data.get("policies", "each")
    policies: str | tuple[str, ...]
    if raw_policies in ("each", "representative", "all"):
        policies = str(raw_policies)
    elif isinstance(raw_policies, list) and raw_policies and all(isinstance(p, str) for p in raw_policies):
        unknown = [p for p in raw_policies if p not in policy_ids]
        if unknown:
            chk.add(data, "policies", f"{where}.policies", f"policy ids of this config ({', '.join(policy_ids)})",
                    unknown)
        policies = tuple(raw_policies)
    else:
        chk.add(data, "policies", f"{where}.policies", "each, representative, all or a list of policy ids",
                raw_policies)
        policies = "each"
    return _episode_set(chk, data, where, base, scene, info, robot, name=name, policies=policies, known=EVAL_KEYS)


def _episode_set(chk: _Checker, data: Mapping[str, Any], where: str, base: Path, scene: str, info: TaskInfo,
                 robot: Mapping[str, Any] | None, *, name: str, policies: str | tuple[str, ...],
                 known: Sequence[str]) -> EvalSet:
    """The episodes of an evaluation set or a correction round (``where`` names it in problems; ``known``: the
    keys it takes): subjects and seeds, attempts, the worker, panels, camera, noise, intruder, faults, overrides,
    tick rate and robot override."""
    chk.keys(data, known, f"{where}.")
    for key in TASK_KEYS:
        if key in data and key not in info.evaluation_keys:
            chk.add(data, key, f"{where}.{key}", f"no {key} (task {scene!r} takes none)", data[key])
    raw_subjects = data.get("subjects")
    if "trials" in data:  # trials: N = subjects 0..N-1 (a trial of a task with no worker is one drawn episode)
        if "subjects" in data:
            chk.add(data, "trials", f"{where}.trials", "either trials or subjects, not both", data["trials"])
        trials = chk.integer(data, "trials", f"{where}.trials", data["trials"], 1, 100_000)
        raw_subjects = f"0..{(trials or 1) - 1}"
    elif not info.subjects and "subjects" not in data:
        chk.add(data, None, f"{where}.trials", "trials: N (how many episodes; this task has no demonstrator)", None)
        raw_subjects = "0..0"
    subjects = None if raw_subjects == "demonstrator" else chk.subjects(data, "subjects", f"{where}.subjects",
                                                                       raw_subjects)
    seed_keys = [k for k in ("seeds", "seed_start", "seed_offset") if k in data]
    seeds = seed_start = seed_offset = None
    if not seed_keys and any(chk.misspelt(data, k) for k in ("seeds", "seed_start", "seed_offset")):
        pass
    elif len(seed_keys) != 1:
        chk.add(data, seed_keys[1] if len(seed_keys) > 1 else None, where,
                "exactly one of seeds, seed_start, seed_offset", seed_keys)
    elif "seeds" in data:
        seeds = chk.seeds(data, "seeds", f"{where}.seeds", data["seeds"])
    elif "seed_start" in data:
        seed_start = chk.integer(data, "seed_start", f"{where}.seed_start", data["seed_start"])
    else:
        seed_offset = chk.integer(data, "seed_offset", f"{where}.seed_offset", data["seed_offset"])
        if raw_subjects != "demonstrator":
            chk.add(data, "seed_offset", f"{where}.seed_offset",
                    "seed_offset only with subjects: demonstrator (it is added to the demonstration's seed)",
                    data["seed_offset"])
    if raw_subjects == "demonstrator" and policies in ("representative",):
        chk.add(data, "subjects", f"{where}.subjects", "named subjects for the representative policy",
                raw_subjects)
    attempts = chk.integer(data, "attempts", f"{where}.attempts", data.get("attempts", 1), 1, 10) or 1
    raw_strategy = data.get("strategy")
    raw_strategies = raw_strategy if isinstance(raw_strategy, list) else [raw_strategy]
    strategies = tuple(chk.strategy(data, "strategy", f"{where}.strategy", s, base) for s in raw_strategies)
    plain = chk.boolean(data, "plain", f"{where}.plain", data.get("plain", False))
    panels = chk.integer(data, "panels", f"{where}.panels", data.get("panels", 1), 1, MAX_PANELS) or 1
    camera = chk.choice(data, "camera", f"{where}.camera", data.get("camera", "segmentation"), CAMERAS)
    noise = chk.noise(data, "noise", f"{where}.noise", data.get("noise"))
    intruder = _intruder(chk, data, "intruder", f"{where}.intruder", data.get("intruder"))
    faults = _faults(chk, data, "faults", f"{where}.faults", data.get("faults"))
    overrides = _subject_overrides(chk, data, "overrides", f"{where}.overrides", data.get("overrides"))
    tick_hz = chk.number(data, "tick_hz", f"{where}.tick_hz", data.get("tick_hz", info.tick_hz), 1.0,
                         1000.0) or info.tick_hz
    if "robot" in data and info.robot_override:
        robot = _robot(chk, data, "robot", f"{where}.robot", data["robot"])
    return EvalSet(name, policies, subjects, seeds, seed_start, seed_offset, attempts, strategies, plain, panels,
                   camera, noise, intruder, overrides, tick_hz, line_of(data), faults, robot)


def load_config(path: str | os.PathLike[str]) -> Config:
    """Read and check a whole experiment config; raises :class:`ConfigError` listing every problem."""
    path = str(path)
    data = load_mapping(path, ConfigError, "the top level: expected a mapping, found {found}")
    chk = _Checker(path, data)
    base = Path(path).resolve().parent
    chk.keys(data, TOP_KEYS, "")
    given_policies = data.get("policies") if isinstance(data.get("policies"), Mapping) else {}
    required = ("name",) + (() if "corrections" in data else ("evaluations",))
    for key in required + (() if given_policies.get("files") else ("demonstrations",)):
        if key not in data and not chk.misspelt(data, key):
            chk.add(data, None, key, "this key (it is required)", None)
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str):
        chk.add(data, "name", "name", "a string", name)
        name = Path(path).stem
    description = str(data.get("description", ""))
    task = data.get("task", "")
    if "task" not in data and chk.misspelt(data, "task"):
        pass
    elif "task" not in data:
        chk.add(data, None, "task", "this key (it is required): a task YAML path or a shipped task name, one of "
                f"{', '.join(_shipped_tasks()) or 'none'}", None)
    elif not isinstance(task, str) or not task:
        chk.add(data, "task", "task", "a task name or a task YAML path", task)
        task = ""
    given_path = task.endswith((".yaml", ".yml"))
    if given_path:
        task = chk.path_or(data, "task", "task", task, base, ()) or ""
    scene, info = "", ANY_TASK
    task_plugin_found: TaskPlugin | None = None
    if isinstance(task, str) and task:
        try:
            task_plugin_found = plugin_for(task)
            scene, info = task_plugin_found.name, task_plugin_found.info(task)
            chk.info = info
        except ValueError as err:
            chk.failed(data, "task", "task", err)
    guards = chk.path_or(data, "guards", "guards", data.get("guards", "shipped"), base, ("shipped", "none"))
    perception = chk.path_or(data, "perception", "perception", data.get("perception", "shipped"), base,
                             ("shipped",))
    limits = chk.mapping(data, "limits", "limits", data.get("limits")) or {}
    chk.keys(limits, LIMIT_KEYS, "limits.")
    wall = chk.number(limits, "wall_seconds", "limits.wall_seconds", limits.get("wall_seconds", 600.0), 1.0) or 600.0
    idle_raw = limits.get("idle_stop", 20.0)
    idle_stop = None if idle_raw is None else chk.number(limits, "idle_stop", "limits.idle_stop", idle_raw, 1.0)
    keep = chk.choice(limits, "keep_runlogs", "limits.keep_runlogs", limits.get("keep_runlogs", "failures"),
                      KEEP_RUNLOGS) or "failures"
    robot = None
    if "robot" in data:
        if not info.robot_override:
            chk.add(data, "robot", "robot", f"no robot override (task {scene!r} takes none)", data["robot"])
        else:
            robot = _robot(chk, data, "robot", "robot", data["robot"])
    if not info.demonstrations and "demonstrations" in data:
        chk.add(data, "demonstrations", "demonstrations", f"no demonstrations (task {scene!r} records none: it "
                "evaluates given policies, policies.files)", "a list")
    demos = (_demonstrations(chk, data.get("demonstrations"), base)
             if "demonstrations" in data and info.demonstrations else [])
    policies = chk.mapping(data, "policies", "policies", data.get("policies")) or {}
    chk.keys(policies, POLICY_KEYS, "policies.")
    each = chk.boolean(policies, "each", "policies.each", policies.get("each", True))
    merged: dict[str, tuple[str, ...]] = {}
    raw_merged = chk.mapping(policies, "merged", "policies.merged", policies.get("merged")) or {}
    demo_ids = [d.id for d in demos]
    for mname, members in raw_merged.items():
        where = f"policies.merged.{mname}"
        if not isinstance(mname, str) or mname in demo_ids:
            chk.add(raw_merged, mname, where, "a policy name that is not a demonstration id", mname)
            continue
        if members == "all":
            merged[mname] = tuple(demo_ids)
        elif isinstance(members, list) and members and all(m in demo_ids for m in members):
            merged[mname] = tuple(members)
        else:
            chk.add(raw_merged, mname, where, f"all or a list of demonstration ids ({', '.join(demo_ids[:4])}, ...)",
                    members)
    files: dict[str, str | Mapping[str, str]] = {}
    raw_files = chk.mapping(policies, "files", "policies.files", policies.get("files")) or {}
    for fname, fpath in raw_files.items():
        where = f"policies.files.{fname}"
        if not isinstance(fname, str) or fname in demo_ids or fname in merged:
            chk.add(raw_files, fname, where, "a policy name not used by a demonstration or a merged policy", fname)
            continue
        if info.agents:
            team = _team_files(chk, raw_files, fname, where, fpath, base, task, info.agents)
            if team is not None:
                files[fname] = team
            continue
        resolved = chk.path_or(raw_files, fname, where, fpath, base, ("shipped",))
        if resolved == "shipped" and task_plugin_found is not None:
            resolved = str(task_plugin_found.shipped_policies(task))
        if resolved is not None:
            files[fname] = resolved
    policy_ids = (demo_ids if each else []) + list(merged) + list(files)
    if not policy_ids and ("demonstrations" in data or raw_files):
        chk.add(policies, None, "policies", "at least one policy (each: true with demonstrations, merged or files)",
                dict(policies))
    representative = data.get("representative", "first_feasible")
    if representative not in REPRESENTATIVE and representative not in policy_ids:
        chk.add(data, "representative", "representative",
                f"{' or '.join(REPRESENTATIVE)} or a policy id of this config", representative)
    raw_evals = data.get("evaluations")
    evals: list[EvalSet] = []
    if "evaluations" not in data:
        pass  # the correction rounds are the config's episodes, or the missing key is reported
    elif not isinstance(raw_evals, list) or not raw_evals:
        chk.add(data, "evaluations", "evaluations", "a non-empty list of evaluation sets", raw_evals)
    else:
        for i, item in enumerate(raw_evals):
            ev = _evaluation(chk, item, i, base, policy_ids, scene, info, robot)
            if ev is not None:
                if any(e.name == ev.name for e in evals):
                    chk.add(item, "name", f"evaluations[{i}].name", "a name not used by another set", ev.name)
                evals.append(ev)
        uses_demonstrator = [e.name for e in evals if e.subjects is None]
        for e in evals:
            if e.subjects is None and e.policies not in ("each",) and not (
                    isinstance(e.policies, tuple) and all(p in demo_ids for p in e.policies)):
                chk.add(data, "evaluations", f"evaluations.{e.name}.subjects",
                        "subjects: demonstrator only with single-demonstration policies", "demonstrator")
        if representative == "first_feasible" or representative == "most_successful":
            if any(e.policies == "representative" for e in evals) and not uses_demonstrator:
                chk.add(data, "representative", "representative",
                        "an evaluation set with subjects: demonstrator (it decides which policy is feasible)",
                        representative)
    corrections = (_corrections(chk, data, base, merged, scene, info, robot, evals)
                   if "corrections" in data else None)
    chk.problems.raise_if_any(ConfigError)
    config = Config(path, name, description, task, guards, perception, str(representative), wall, idle_stop, keep,
                    tuple(demos), each, merged, files, tuple(evals), scene=scene, corrections=corrections)
    return _with_hash(config, data)


def _corrections(chk: _Checker, data: Mapping[str, Any], base: Path, merged: Mapping[str, tuple[str, ...]],
                 scene: str, info: TaskInfo, robot: Mapping[str, Any] | None,
                 evals: Sequence[EvalSet]) -> Corrections | None:
    """The ``corrections:`` section: a merged policy to start from, the operator, how long stuck before it takes
    over, and the rounds (each an evaluation set's keys, on subjects no earlier round had)."""
    section = chk.mapping(data, "corrections", "corrections", data["corrections"])
    if section is None:
        return None
    chk.keys(section, CORRECTION_KEYS, "corrections.")
    if not info.takeover:
        chk.add(data, "corrections", "corrections", f"no correction rounds (task {scene!r} has no takeover)",
                "a mapping")
        return None
    policy = section.get("policy")
    if not isinstance(policy, str) or policy not in merged:
        chk.add(section, "policy" if "policy" in section else None, "corrections.policy",
                f"a merged policy of this config ({', '.join(merged) or 'none: policies.merged is empty'})", policy)
        policy = "?"
    operator = chk.choice(section, "operator", "corrections.operator", section.get("operator", "scripted"),
                          OPERATORS) or "scripted"
    after = chk.number(section, "takeover_after", "corrections.takeover_after",
                       section.get("takeover_after", TAKEOVER_AFTER), 0.1) or TAKEOVER_AFTER
    raw_rounds = section.get("rounds")
    if not isinstance(raw_rounds, list) or not raw_rounds:
        chk.add(section, "rounds" if "rounds" in section else None, "corrections.rounds",
                "a non-empty list of rounds (each an evaluation set's keys: subjects, seed_start, faults, ...)",
                raw_rounds)
        raw_rounds = []
    rounds: list[EvalSet] = []
    seen: dict[int, int] = {}
    taken = {e.name for e in evals}
    for r, item in enumerate(raw_rounds):
        where = f"corrections.rounds[{r}]"
        if not isinstance(item, Mapping):
            chk.add(raw_rounds, r, where, "a mapping of an evaluation set's keys", item)
            continue
        name = ROUND_SET.format(r)
        if name in taken:
            chk.add(item, None, where, f"no evaluation set named {name} (the round's episodes are that set)", name)
        ev = _episode_set(chk, item, where, base, scene, info, robot, name=name,
                          policies=(Corrections(str(policy), operator, after, ()).policy_of(r),), known=ROUND_KEYS)
        if ev.subjects is None:
            chk.add(item, "subjects", f"{where}.subjects", "new subjects (a range, an index or a list)",
                    item.get("subjects"))
        again = sorted({s: seen[s] for s in ev.subjects or () if s in seen}.items())
        if again:
            chk.add(item, "subjects", f"{where}.subjects", "subjects no earlier round has",
                    ", ".join(f"{s} (round {earlier})" for s, earlier in again[:5]))
        seen.update({s: r for s in ev.subjects or () if s not in seen})
        rounds.append(ev)
    return Corrections(str(policy), operator, after, tuple(rounds))


def _team_files(chk: _Checker, container: Any, key: str, where: str, value: Any, base: Path,
                task: str, agents: Sequence[str]) -> dict[str, str] | None:
    """A team's policy files: ``shipped`` (the task's shipped policy of every robot) or AGENT -> path | shipped."""
    shipped = plugin_for(task).shipped_policies(task)
    assert isinstance(shipped, dict), "a team task ships a policy per robot"
    if value == "shipped":
        return dict(shipped)
    data = chk.mapping(container, key, where, value)
    if not data:
        chk.add(container, key, where, f"shipped or a mapping of each robot ({', '.join(agents)}) to its policy file",
                value)
        return None
    out: dict[str, str] = {}
    for agent in agents:
        if agent not in data:
            chk.add(data, None, f"{where}.{agent}", "this robot's policy (a file or shipped)", None)
    for agent, fpath in data.items():
        if agent not in agents:
            chk.add(data, agent, f"{where}.{agent}", f"a robot of the task ({', '.join(agents)})", agent)
            continue
        resolved = chk.path_or(data, agent, f"{where}.{agent}", fpath, base, ("shipped",))
        if resolved is not None:
            out[agent] = shipped[agent] if resolved == "shipped" else resolved
    return out


def _shipped_tasks() -> list[str]:
    """The shipped task names of every installed task plugin (what ``task:`` takes besides a path)."""
    return sorted({name for p in plugins().values() for name in p.shipped_tasks()})


def _file_digest(path: str | None) -> str | None:
    if path is None or not Path(path).is_file():
        return None
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def _with_hash(config: Config, raw: Any) -> Config:
    """The config hash: the normalised config plus the content of every file it names (strategies, guards, ...),
    so results from an edited strategy file are never mixed with older ones."""
    from dataclasses import asdict, replace

    body = asdict(replace(config, path="", raw={}))
    if body["corrections"] is None:
        del body["corrections"]  # a config without correction rounds keeps the hash it had before they existed
    files = {p: _file_digest(p) for p in _named_files(config)}
    text = json.dumps({"config": body, "files": files}, sort_keys=True, default=str)
    return replace(config, hash=hashlib.sha256(text.encode()).hexdigest()[:16], raw=dict(raw))


def _named_files(config: Config) -> list[str]:
    names = [config.guards, config.perception, config.task]
    names += [p for f in config.files.values() for p in ([f] if isinstance(f, str) else f.values())]
    names += [d.strategy for d in config.demonstrations]
    rounds = config.corrections.rounds if config.corrections is not None else ()
    names += [s for e in (*config.evaluations, *rounds) for s in e.strategies]
    return sorted({n for n in names if n and (n.endswith((".yaml", ".yml")))})
