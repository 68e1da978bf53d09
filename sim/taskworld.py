"""`TaskWorld`: what every task's simulated world shares — one physics client, closed with the world (also as a
context manager), and the relation kinds and monitored variables its recordings and run logs declare."""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar, TypeVar

from sim.physics import Physics

W = TypeVar("W", bound="TaskWorld")


class TaskWorld:
    """The base of a task's world. A subclass sets :attr:`physics` when it is built, and its tables as the class
    attributes :attr:`RELATION_KINDS` and :attr:`VARIABLES`."""

    physics: Physics
    RELATION_KINDS: ClassVar[Mapping[str, str]] = {}
    """Relation type -> ``spatial`` | ``kinematic``."""
    VARIABLES: ClassVar[Mapping[str, str]] = {}
    """Monitored variable -> unit."""

    @property
    def relation_kinds(self) -> dict[str, str]:
        """Relation type -> ``spatial`` | ``kinematic``."""
        return dict(self.RELATION_KINDS)

    @property
    def variables_units(self) -> dict[str, str]:
        """Monitored variable -> unit."""
        return dict(self.VARIABLES)

    def close(self) -> None:
        """Disconnect the physics client."""
        self.physics.close()

    def __enter__(self: W) -> W:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
