"""Skill registry filled from the `wrc.skills` entry-point group; each call reads the installed plugins afresh."""
from __future__ import annotations

import importlib.metadata as metadata
from typing import Any, Iterable

from skills.skill import Skill

GROUP = "wrc.skills"


class UnknownSkillError(KeyError):
    """No skill of that name is registered; the message lists the known ones."""

    def __str__(self) -> str:
        return str(self.args[0])


class SkillRegistry:
    """Skills by name, from entry points (default: those installed, read now).

    Args:
        entry_points: The entry points to use (e.g. from `distributions_entry_points`); None reads the
            `wrc.skills` group of the current environment (sys.path) at construction.
    """

    def __init__(self, entry_points: Iterable[metadata.EntryPoint] | None = None) -> None:
        eps = list(metadata.entry_points(group=GROUP) if entry_points is None else entry_points)
        self._eps: dict[str, metadata.EntryPoint] = {}
        for ep in eps:
            self._eps.setdefault(ep.name, ep)

    @classmethod
    def from_distributions(cls, distributions: Iterable[metadata.Distribution]) -> "SkillRegistry":
        """A registry from the `wrc.skills` entry points of the given distributions only."""
        return cls(ep for d in distributions for ep in d.entry_points if ep.group == GROUP)

    def available(self) -> list[str]:
        """Registered skill names, sorted."""
        return sorted(self._eps)

    def get(self, name: str) -> type[Skill]:
        """The skill class registered as `name`."""
        if name not in self._eps:
            raise UnknownSkillError(f"unknown skill {name!r}; known skills: {', '.join(self.available())}")
        cls = self._eps[name].load()
        if not (isinstance(cls, type) and issubclass(cls, Skill)):
            raise TypeError(f"entry point {name!r} = {self._eps[name].value!r} is not a Skill subclass")
        return cls

    def make(self, name: str, **config: Any) -> Skill:
        """Instantiate the skill `name` with `config` (e.g. model=..., parameters)."""
        return self.get(name)(**config)

    def describe(self) -> list[tuple[str, str]]:
        """(name, one-line description) of every registered skill."""
        return [(n, self.get(n).description) for n in self.available()]


def available() -> list[str]:
    """Names of the installed skills."""
    return SkillRegistry().available()


def make(name: str, **config: Any) -> Skill:
    """Instantiate an installed skill; raises UnknownSkillError listing the known ones."""
    return SkillRegistry().make(name, **config)


def moves(name: str) -> frozenset[str]:
    """What the installed skill ``name`` moves (`Skill.moves`: chassis, arm, tool); raises UnknownSkillError."""
    return SkillRegistry().get(name).moves


def describe() -> list[tuple[str, str]]:
    """(name, one-line description) of every installed skill (for `wrc skills`)."""
    return SkillRegistry().describe()
