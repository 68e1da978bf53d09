"""The safety layer of a simulated episode (``executive.safety``): the motion guards of a guard file, evaluated on
the episode's monitored variables and true semantic graph (the robot's safety sensors, not its camera), under every
skill whoever commands it: the executive's runtime and the demonstration operators alike."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from executive.datafiles import shipped_policy
from executive.events import EventName
from executive.guards import GuardContext, GuardSchema, GuardSet, load_guards
from executive.safety import OnEvent, SafetyLayer
from sim.panel_installation.episode import Episode
from skills import registry


def default_guard_file() -> Path:
    """The guard file whose motion guards protect a demonstration: the shipped policy's ``guards.yaml``."""
    return shipped_policy().with_name("guards.yaml")


def episode_schema(episode: Episode) -> GuardSchema:
    """What guards may speak of in this episode: its variables, entity and relation types, the registered skills."""
    vocab = episode.vocabulary
    skills = frozenset(registry.available())
    return GuardSchema(variables=episode.variables_units, entity_types={e.type for e in vocab.entities.values()},
                       relation_types=dict(vocab.relation_kinds), behaviours=skills, transitions=set(),
                       known_behaviours=skills)


def safety_layer(episode: Episode, guards: GuardSet | str | Path | None = None, *,
                 on_event: OnEvent | None = None) -> SafetyLayer:
    """The layer for ``episode``'s robot: the motion guards of ``guards`` (a checked set or a file; default
    :func:`default_guard_file`)."""
    if not isinstance(guards, GuardSet):
        guards = load_guards(guards or default_guard_file(), episode_schema(episode))
    types = {e.id: e.type for e in episode.vocabulary.entities.values()}

    def context() -> GuardContext:
        return GuardContext(episode.variables(), episode.ground_truth(), types)

    clock: Callable[[], float] = lambda: episode.time  # noqa: E731
    kinematic = frozenset(k for k, kind in episode.vocabulary.relation_kinds.items() if kind.value == "kinematic")
    def referee(kind: str, _skill: str, _detail: str) -> None:
        if kind == EventName.SAFETY_HOLD:
            episode.protective_stop("safety_hold")

    horizon = 2.0 * episode.task.referee.lookahead

    def govern(speed: float) -> GuardContext:
        # The guards' view with the override at `speed`, looking twice as far ahead as the guards themselves: the
        # governor slows the robot before the guards would stop it.
        variables = episode.variables()
        variables.update(episode.semantics.stop(horizon, cap=speed))
        return GuardContext(variables, episode.ground_truth(), types)

    def set_speed(speed: float) -> None:
        episode.robot.speed_override = speed

    return SafetyLayer(guards, context, clock, on_event=on_event, kinematic=kinematic, observers=[referee],
                       govern=govern, set_speed=set_speed)
