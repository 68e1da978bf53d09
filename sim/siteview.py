"""A simulated world as one robot's runtime sees it (``executive.runtime.World``), where what the robot perceives is
the ground truth's relations that its perception file makes perceptible (the site's cameras and force sensors): the
view a task plugin's episode hands to ``executive.runtime.Runtime``. Names no task.

The world it wraps gives ``time``, ``physics``, ``finished``, ``entities``, ``vocabulary``, ``ground_truth()``,
``variables()`` and ``outcome()`` (with ``record_fields()``); a subclass says which robot is the view's
(:attr:`SiteView.robot`), and whether the view steps the world or something else does (a team).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from executive.observability import Observability
from executive.observation import Observation


class SiteView:
    """One robot's view of ``world`` through ``observability``; ``relation_kinds`` are the world's relation types
    (the oracle's view perceives all of them)."""

    def __init__(self, world: Any, observability: Observability, relation_kinds: Iterable[str]) -> None:
        self.world = world
        self.observability = observability
        self._ids = [e.id for e in world.entities]
        self._everything = Observability.everything(list(relation_kinds))

    @property
    def robot(self) -> Any:
        raise NotImplementedError

    @property
    def time(self) -> float:
        return self.world.time  # type: ignore[no-any-return]

    @property
    def control_period(self) -> float:
        return float(self.world.physics.timestep)

    @property
    def finished(self) -> bool:
        return self.world.finished  # type: ignore[no-any-return]

    def perceive(self) -> tuple[Observation, Mapping[str, Any]]:
        obs = Observation.build(self.world.time, self.world.ground_truth().relations, self.world.vocabulary,
                                self.observability, self._ids)
        return obs, self.world.variables()

    def truth(self) -> Observation:
        """The whole ground truth now, for the oracle (``executive.oracle``): every entity, every relation."""
        return Observation.build(self.world.time, self.world.ground_truth().relations, self.world.vocabulary,
                                 self._everything, self._ids)

    def step(self) -> None:
        """One physics step of the world per control cycle (a team's view overrides it: the team steps)."""
        self.world.step()

    def outcome(self) -> Mapping[str, Any]:
        return self.world.outcome().record_fields()

    def activity(self) -> str | None:
        return None

    def behaviour_started(self, name: str) -> None:
        """Told when the runtime starts a behaviour (nothing by default)."""

    def give_up(self, behaviour: str, goal: Mapping[str, Any], attempts: int, message: str) -> None:
        """Told when the executive gives up on ``behaviour`` at ``goal`` (``executive.attempts``): the episode ends
        at once as a ``skill_failure`` (the world's ``fail``) naming the skill, its goal, the attempts and the last
        failure's message."""
        self.world.fail("skill_failure", **skill_failure(behaviour, goal, attempts, message))


def skill_failure(behaviour: str, goal: Mapping[str, Any], attempts: int, message: str) -> dict[str, Any]:
    """The details of an episode that ends because the executive gave up on a behaviour: ``skill``, ``goal``,
    ``attempts``, ``message`` (JSON-ready: a NumPy scalar becomes its number, other values that are not numbers
    or text become text)."""
    return {"skill": behaviour, "goal": {k: _plain(v) for k, v in goal.items()}, "attempts": int(attempts),
            "message": message}


def _plain(value: Any) -> Any:
    if hasattr(value, "item") and callable(value.item):
        value = value.item()
    return value if value is None or isinstance(value, (bool, int, float, str)) else str(value)
