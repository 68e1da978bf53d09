"""What the executive knows of the robot's skills: a catalogue it is handed, never the ``skills`` package.

The executive names no skill. Whoever builds a tree or learns a policy hands it a :class:`SkillCatalogue`: which
skills there are, what each moves, the goal keys each takes, and how to make one for a skill leaf::

    from skills.registry import SkillRegistry    # the sim and the tests: the installed skills
    compile_tree(model, guards, observability, skills=SkillRegistry())
    learn(paths, skills=SkillRegistry())

The executive's own commands (``wrc learn``, ``viz``, ``export``, ``guards``, ``skills``) may not import ``skills``
(the layers: docs/architecture.md); they read the same ``wrc.skills`` entry points with :class:`InstalledSkills`,
of which ``skills.registry.SkillRegistry`` is the kind that also checks every entry point is a ``skills.skill.Skill``.
:class:`StaticCatalogue` lists given skills (a test, a robot whose skills are not plugins).

Here too, because the executive reads them while it runs: :class:`SkillStatus` (what a skill's ``step()`` returns),
what the executive needs of a skill (:class:`LeafSkill`: set up, started, then a :class:`SkillHandle` stepped,
polled and stopped) and the parts a skill may move (:data:`PARTS`, :data:`MOVING_PARTS`).
"""

from __future__ import annotations

import enum
import importlib.metadata as metadata
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

__all__ = ["GROUP", "MOVING_PARTS", "PARTS", "InstalledSkills", "LeafSkill", "SkillCatalogue", "SkillHandle",
           "SkillInfo", "SkillStatus", "StaticCatalogue", "UnknownSkillError", "unknown_skill"]


class SkillStatus(str, enum.Enum):
    """Result of one ``step()`` of a skill."""

    RUNNING = "RUNNING"
    """The skill is still working (or still braking after ``stop()``)."""
    SUCCESS = "SUCCESS"
    """The goal is reached, verified on the measured state."""
    FAILURE = "FAILURE"
    """The goal cannot be or was not reached (or the skill was stopped); ``feedback_message`` says why."""


class SkillHandle(Protocol):
    """A started skill as its commander sees it: what the skill driver steps every control cycle and a skill leaf
    polls and stops (a skill, or a skill under the safety layer, ``executive.safety.Safeguarded``)."""

    @property
    def name(self) -> str:
        """The skill's registered name."""

    @property
    def status(self) -> SkillStatus | None:
        """RUNNING until it ends (also while braking after :meth:`stop`); None before it is started."""

    @property
    def feedback_message(self) -> str:
        """What it is doing or why it ended, for a person."""

    @property
    def at_rest(self) -> bool:
        """The robot parts it moves are at rest (after it ended, or braking is over)."""

    def step(self) -> SkillStatus | None:
        """One control cycle; never blocks."""

    def stop(self) -> None:
        """Protective stop: brake within the stop limits and end in FAILURE (keep stepping until it ends)."""


class LeafSkill(SkillHandle, Protocol):
    """What a skill leaf needs of a skill it is handed (``SkillCatalogue.make``): connected to the robot once,
    started towards a goal per call, then stepped, polled and stopped as a :class:`SkillHandle`."""

    def setup(self, robot: Any) -> None:
        """Connect to the robot (a ``skills.interface.RobotInterface``)."""

    def start(self, goal: Mapping[str, Any]) -> None:
        """Begin working towards ``goal``; raises (saying why) on a bad goal or an unreachable pose."""


MOVING_PARTS = frozenset({"chassis", "arm"})
"""The parts whose motion can reach a person: a skill that moves one of them runs under the motion guards."""

PARTS = MOVING_PARTS | {"tool"}
"""What a skill may declare it moves (``SkillInfo.moves``): the chassis, the arm, the tool (the suction cup's
vacuum)."""

GROUP = "wrc.skills"
"""The entry-point group of the skills: name = the skill, value = ``module:Class``."""


class UnknownSkillError(KeyError):
    """No skill of that name is in the catalogue; the message lists the known ones."""

    def __str__(self) -> str:
        return str(self.args[0])


def unknown_skill(name: str, known: Iterable[str], where: str = "") -> UnknownSkillError:
    """The error for a skill ``name`` the catalogue lacks (``where``: what named it, e.g. ``FILE:LINE: ``)."""
    return UnknownSkillError(f"{where}unknown skill {name!r}; known skills: {', '.join(sorted(known)) or 'none'}")


@dataclass(frozen=True)
class SkillInfo:
    """What the executive knows of one skill."""

    name: str
    moves: frozenset[str]
    """What it moves, among :data:`PARTS`: a skill that moves the chassis or the arm runs under the motion guards."""
    goal_keys: frozenset[str]
    """The names it takes from its goal (or configuration): a monitored variable so named indexes places
    (``executive.learning.place_variables``)."""
    description: str = ""
    """One line, for ``wrc skills``."""

    def __post_init__(self) -> None:
        unknown = set(self.moves) - PARTS
        if unknown:
            raise ValueError(f"skill {self.name!r} moves {sorted(unknown)}; a skill moves some of {sorted(PARTS)}")


class SkillCatalogue(Protocol):
    """The skills a tree may call and a policy may be learned with."""

    def names(self) -> list[str]:
        """The skills' names, sorted."""
        ...

    def info(self, name: str) -> SkillInfo:
        """What the executive knows of the skill ``name``; :class:`UnknownSkillError` listing the known ones."""
        ...

    def make(self, name: str, **config: Any) -> LeafSkill:
        """A new skill ``name`` configured with ``config`` (``model=`` the robot model), ready for ``setup(robot)``;
        :class:`UnknownSkillError` listing the known ones."""
        ...


class StaticCatalogue:
    """A catalogue of the skills given; ``make(name, **config)`` makes one (None: the catalogue makes none)."""

    def __init__(self, skills: Iterable[SkillInfo], make: Callable[..., Any] | None = None) -> None:
        self._skills = {s.name: s for s in skills}
        self._make = make

    def names(self) -> list[str]:
        return sorted(self._skills)

    def info(self, name: str) -> SkillInfo:
        if name not in self._skills:
            raise unknown_skill(name, self._skills)
        return self._skills[name]

    def make(self, name: str, **config: Any) -> Any:
        self.info(name)
        if self._make is None:
            raise TypeError(f"this catalogue describes skills but makes none (skill {name!r})")
        return self._make(name, **config)


_Installed = TypeVar("_Installed", bound="InstalledSkills")


class InstalledSkills:
    """The skills installed through the ``wrc.skills`` entry points (:data:`GROUP`), read at construction; a skill
    class is loaded when it is first asked for.

    A skill is a class with ``description`` (str), ``parameters`` (a mapping: its goal keys) and ``moves`` (some of
    :data:`PARTS`) whose constructor takes ``model=`` and the parameters.

    Args:
        entry_points: The entry points to use (e.g. from :meth:`from_distributions`); None reads the ``wrc.skills``
            group of the current environment (``sys.path``).
    """

    def __init__(self, entry_points: Iterable[metadata.EntryPoint] | None = None) -> None:
        eps = list(metadata.entry_points(group=GROUP) if entry_points is None else entry_points)
        self._eps: dict[str, metadata.EntryPoint] = {}
        for ep in eps:
            self._eps.setdefault(ep.name, ep)

    @classmethod
    def from_distributions(cls: type[_Installed], distributions: Iterable[metadata.Distribution]) -> _Installed:
        """The skills of the ``wrc.skills`` entry points of the given distributions only."""
        return cls(ep for d in distributions for ep in d.entry_points if ep.group == GROUP)

    def names(self) -> list[str]:
        return sorted(self._eps)

    def get(self, name: str) -> Any:
        """The skill class registered as ``name``; TypeError when the entry point is not a skill."""
        if name not in self._eps:
            raise unknown_skill(name, self._eps)
        cls = self._eps[name].load()
        problem = self._not_a_skill(cls)
        if problem:
            raise TypeError(f"entry point {name!r} = {self._eps[name].value!r} is not {problem}")
        return cls

    def _not_a_skill(self, obj: Any) -> str:
        """What ``obj`` is not, to be a skill ("" when it is one)."""
        if not isinstance(obj, type):
            return "a class"
        if not (isinstance(getattr(obj, "description", None), str) and isinstance(getattr(obj, "parameters", None),
                                                                                  Mapping) and hasattr(obj, "moves")):
            return "a skill class: it needs description (str), parameters (a mapping) and moves"
        return ""

    def info(self, name: str) -> SkillInfo:
        cls = self.get(name)
        return SkillInfo(name, frozenset(cls.moves), frozenset(cls.parameters), cls.description)

    def make(self, name: str, **config: Any) -> Any:
        return self.get(name)(**config)

    def describe(self) -> list[tuple[str, str]]:
        """(name, one-line description) of every skill (``wrc skills``)."""
        return [(n, self.info(n).description) for n in self.names()]
