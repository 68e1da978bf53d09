"""The worker strategy file format: a YAML step list the worker engine (:mod:`sim.panel_installation.worker`) acts out.

Strategies ship under ``sim/panel_installation/strategies/`` (:data:`STRATEGIES`) and load by name or path with
:func:`load_strategy`, which checks the whole file and raises :class:`StrategyError` listing every problem as
``FILE:LINE: ...``. The steps run once per panel, then the ``finally`` steps once:

``walk: PLACE | [PLACE, ...]``   walk a route of task places (``nail`` is relative to the current slot)
``sidestep: PLACE | [PLACE, ...]``   the same without turning first (keeps facing the way it faces)
``pick: {object: panel|gun, hand: right|left}``   reach, grip (fixed constraint hand <-> object), lift
``present: {hand}``   bring the held panel's room-side face to the robot's cup
``let_go: {hand}``   open the hand (remove the constraint) and pull it back
``place: {hand}``   put the held object back where it was picked from, and let go
``place: {hand, on: table}``   put the held panel on the stack where it was first picked from, and let go
``wait: robot_attached | panel_at_slot | robot_released | robot_left | robot_back``   wait, reactively, on the
    robot (``robot_back``: at rest at its receiving location and configuration, done backing off)
``nail: N``   drive the next N nails into the current panel with the gun held in either hand
``pause: SECONDS``

An optional ``on_drop`` section says what the worker does when the current panel falls (no nail, held by nobody,
below z 0.5) or is torn from the robot's cup while the worker holds it: a mapping of named *variants*, each a step
list. Each subject uses one variant (:meth:`sim.panel_installation.subject.Subject.on_drop_variant`). When a panel
drops, the worker stops its program (after an intrusion in progress), runs the variant, then the current panel's
main steps from the step after the first ``let_go`` (the handover), then the later panels and ``finally``; a second
drop runs the variant again. In ``on_drop`` steps (only there) ``walk``/``sidestep`` know the place ``dropped``
(beside the dropped panel, on its side away from the robot, facing it), and ``pick: {object: panel}`` picks the
current panel wherever it lies (floor, leaning, the stack). The steps that fetch the panel (``wait: robot_left``
or ``robot_back``, ``walk: dropped``, ``pick: {object: panel}``) are skipped while the worker already holds the current panel (it was
torn from the cup), so one variant serves both cases. A strategy without ``on_drop`` ends the episode as
``panel_dropped`` when its panel falls.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.datafiles import resolve
from executive.problems import FileProblems, Problems, brief_repr, did_you_mean, short, unknown_key
from executive.yamlfile import line_of, load_mapping, unknown_keys

NAILS_PER_PANEL = 4
"""Nails that fix one panel (one per corner)."""

STRATEGIES = ("panel_first", "panel_and_gun", "two_then_two")
"""The shipped strategies; subject ``i`` uses ``STRATEGIES[i % 3]`` unless told otherwise."""
CONDITIONS = ("robot_attached", "panel_at_slot", "robot_released", "robot_left", "robot_back")
"""What a ``wait`` step can wait for."""
DROPPED = "dropped"
"""The place beside the dropped panel (``on_drop`` steps only)."""
STEP_KEYS = ("walk", "sidestep", "pick", "present", "let_go", "place", "wait", "nail", "pause")
"""The steps a strategy is made of."""
TOP_KEYS = ("name", "description", "release_after_nails", "steps", "finally", "on_drop")
"""The keys of a strategy file."""
ARG_KEYS = {"pick": ("object", "hand"), "present": ("hand",), "let_go": ("hand",), "place": ("hand", "on")}
"""The keys of the mapping argument of each step that takes one."""


class StrategyError(FileProblems):
    """A strategy file that cannot be used: every problem once, as ``FILE:LINE: ...`` (``FILE:7: steps[1]: unknown
    step 'dance'; ...``)."""

    what = "strategy"


@dataclass(frozen=True)
class Strategy:
    """A worker strategy loaded from YAML."""

    name: str
    description: str
    release_after_nails: int
    steps: tuple[Mapping[str, Any], ...]
    final: tuple[Mapping[str, Any], ...]
    path: str
    on_drop: Mapping[str, tuple[Mapping[str, Any], ...]] = field(default_factory=dict)
    """Named recovery variants (step lists), in file order; empty: a fallen panel ends the episode."""

    @property
    def resume_at(self) -> int:
        """Index in ``steps`` after the first ``let_go`` (the handover): where a recovery goes on."""
        for i, step in enumerate(self.steps):
            if "let_go" in step:
                return i + 1
        raise ValueError(f"{self.path}: strategy {self.name!r} has no let_go step to resume after a drop")


def fetches(step: Mapping[str, Any]) -> bool:
    """Whether ``step`` fetches a dropped panel (``wait: robot_left`` or ``robot_back``, a walk to ``dropped``,
    ``pick: {object: panel}``): in an ``on_drop`` variant it is skipped while the worker holds the current panel."""
    (name, arg), = step.items()
    if name in ("walk", "sidestep"):
        return DROPPED in (arg if isinstance(arg, list) else [arg])
    return (name == "wait" and arg in ("robot_left", "robot_back")) or (name == "pick" and arg.get("object") == "panel")


def _check_arg(name: str, arg: Any, places: Sequence[str] | None, on_drop: bool) -> str | None:
    """What is wrong with the argument of step ``name`` (``.KEY: problem``), or None; ``on_drop``: the step is in
    an ``on_drop`` variant (the place ``dropped`` is known)."""
    if name in ("walk", "sidestep"):
        route = arg if isinstance(arg, list) else [arg]
        if not route or not all(isinstance(r, str) for r in route):
            return f".{name}: a place name or a list of them, got {brief_repr(arg)}"
        extra = [DROPPED] if on_drop else []
        unknown = [r for r in route if (r not in [*places, *extra] if places is not None
                                        else r == DROPPED and not on_drop)]
        if unknown:
            hint = "" if on_drop else f" ('{DROPPED}' only in on_drop steps)"
            known = ", ".join([*(places or ()), *extra])
            return f".{name}: unknown place {short(repr(unknown[0]))}; known: {known}{hint}"
    elif name in ("pick", "present", "let_go", "place"):
        extra = [key for key in arg if key not in ARG_KEYS[name]] if isinstance(arg, Mapping) else []
        if extra:
            return f".{name}: {unknown_key(extra[0], ARG_KEYS[name], given=arg)}"
        if not isinstance(arg, Mapping) or arg.get("hand") not in ("right", "left"):
            return f".{name}.hand: 'right' or 'left', got {brief_repr(arg)}"
        if name == "pick" and arg.get("object") not in ("panel", "gun"):
            return f".pick.object: 'panel' or 'gun', got {brief_repr(arg.get('object'))}"
        if name == "place" and arg.get("on", "table") != "table":
            return f".place.on: 'table' (the stack the panel was first picked from), got {brief_repr(arg.get('on'))}"
    elif name == "wait":
        if not isinstance(arg, str) or arg not in CONDITIONS:
            return f".wait: one of {', '.join(CONDITIONS)}, got {brief_repr(arg)}"
    elif name == "nail":
        if isinstance(arg, bool) or not isinstance(arg, int) or not 1 <= arg <= NAILS_PER_PANEL:
            return f".nail: a count 1..{NAILS_PER_PANEL}, got {brief_repr(arg)}"
    elif name == "pause":
        if isinstance(arg, bool) or not isinstance(arg, (int, float)) or not (0 <= arg < math.inf):
            return f".pause: seconds >= 0, got {brief_repr(arg)}"
    return None


def check_step(step: Any, where: str, line: int, places: Sequence[str] | None,
               problems: Problems, on_drop: bool = False) -> Mapping[str, Any] | None:
    """The step ``{name: argument}``, or None after adding its problem (at ``line``) to ``problems``; ``on_drop``:
    the step is in an ``on_drop`` variant."""
    if not isinstance(step, Mapping) or len(step) != 1:
        problems.note(line, f"{where}: a step is a one-key mapping ({', '.join(STEP_KEYS)}), got {brief_repr(step)}")
        return None
    (name, arg), = step.items()
    if name not in STEP_KEYS:
        problems.note(line, f"{where}: unknown step {short(repr(name))}{did_you_mean(name, STEP_KEYS)}; known: "
                            f"{', '.join(STEP_KEYS)}")
        return None
    if name == "place" and isinstance(arg, Mapping) and True in arg:  # YAML 1.1 reads the key `on` as true
        arg = {("on" if key is True else key): value for key, value in arg.items()}
    wrong = _check_arg(name, arg, places, on_drop)
    if wrong is not None:
        problems.note(line, where + wrong)
        return None
    return {name: arg}


def _steps(data: Mapping[str, Any], key: str, places: Sequence[str] | None,
           problems: Problems) -> tuple[Mapping[str, Any], ...]:
    raw = data.get(key, [])
    if not isinstance(raw, list) or (key == "steps" and not raw):
        problems.note(line_of(data, key), "keys 'steps' (non-empty) and 'finally' must be lists of steps")
        return ()
    checked = [check_step(step, f"{key}[{i}]", line_of(raw, i), places, problems) for i, step in enumerate(raw)]
    return tuple(step for step in checked if step is not None)


def _on_drop(data: Mapping[str, Any], steps: tuple[Mapping[str, Any], ...], places: Sequence[str] | None,
             problems: Problems) -> dict[str, tuple[Mapping[str, Any], ...]]:
    """The checked ``on_drop`` variants (empty when the key is absent)."""
    if "on_drop" not in data:
        return {}
    raw = data["on_drop"]
    if not isinstance(raw, Mapping) or not raw:
        problems.note(line_of(data, "on_drop"), "key 'on_drop' must be a non-empty mapping of variant names to step "
                                                f"lists, got {brief_repr(raw)}")
        return {}
    if steps and not any("let_go" in step for step in steps):
        problems.note(line_of(data, "on_drop"), "key 'on_drop' needs a let_go step in 'steps' (the handover) to "
                                                "resume after")
    out: dict[str, tuple[Mapping[str, Any], ...]] = {}
    for name, variant in raw.items():
        if not isinstance(name, str) or not isinstance(variant, list) or not variant:
            problems.note(line_of(raw, name), f"on_drop.{short(str(name))}: a variant is a non-empty list of steps, "
                                              f"got {brief_repr(variant)}")
            continue
        checked = [check_step(step, f"on_drop.{name}[{i}]", line_of(variant, i), places, problems, on_drop=True)
                   for i, step in enumerate(variant)]
        out[name] = tuple(step for step in checked if step is not None)
    return out


def load_strategy(name_or_path: str | Path, places: Sequence[str] | None = None) -> Strategy:
    """Load a strategy by shipped name or path; checks every step (and the places, when given) and raises
    :class:`StrategyError` listing every problem at its line."""
    path = resolve(name_or_path, package="sim.panel_installation", folder="strategies", what="strategy",
                   error=StrategyError)
    data = load_mapping(path, StrategyError, "the top level must be a mapping")
    problems = Problems(path)
    unknown_keys(data, TOP_KEYS, problems)
    for key in ("name", "release_after_nails", "steps"):
        if key not in data:
            problems.note(line_of(data), f"missing key '{key}'")
    name = data.get("name")
    if "name" in data and (not isinstance(name, str) or not name):
        problems.note(line_of(data, "name"), f"key 'name' must be a non-empty string, got {brief_repr(name)}")
    description = data.get("description", "")
    if not isinstance(description, str):
        problems.note(line_of(data, "description"), f"key 'description' must be text, got {brief_repr(description)}")
    release = data.get("release_after_nails")
    if "release_after_nails" in data and (isinstance(release, bool) or not isinstance(release, int)
                                          or not 1 <= release <= NAILS_PER_PANEL):
        problems.note(line_of(data, "release_after_nails"),
                      f"key 'release_after_nails' must be 1..{NAILS_PER_PANEL}, got {brief_repr(release)}")
    steps = _steps(data, "steps", places, problems) if "steps" in data else ()
    final = _steps(data, "finally", places, problems)
    on_drop = _on_drop(data, steps, places, problems)
    problems.raise_if_any(StrategyError, in_line_order=True)
    return Strategy(str(name), str(description), release, steps, final, str(path), on_drop)
