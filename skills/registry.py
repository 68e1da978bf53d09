"""Skill registry filled from the `wrc.skills` entry-point group; each call reads the installed plugins afresh.

A `SkillRegistry` is the executive's `executive.catalogue.SkillCatalogue` of the installed skills: the sim, its
commands and the tests hand one to `compile_tree` and `learn`.
"""
from __future__ import annotations

from typing import Any

from executive.catalogue import InstalledSkills
from skills.skill import Skill


class SkillRegistry(InstalledSkills):
    """Skills by name, from entry points (default: those installed, read now), each a `Skill` subclass.

    Args:
        entry_points: The entry points to use (e.g. from `from_distributions`); None reads the `wrc.skills` group
            of the current environment (sys.path) at construction.
    """

    def _not_a_skill(self, obj: Any) -> str:
        return "" if isinstance(obj, type) and issubclass(obj, Skill) else "a Skill subclass"

    def available(self) -> list[str]:
        """Registered skill names, sorted."""
        return self.names()

    def get(self, name: str) -> type[Skill]:
        """The skill class registered as `name`; `executive.catalogue.UnknownSkillError` lists the known ones."""
        cls: type[Skill] = super().get(name)
        return cls

    def make(self, name: str, **config: Any) -> Skill:
        """Instantiate the skill `name` with `config` (e.g. model=..., parameters)."""
        return self.get(name)(**config)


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
