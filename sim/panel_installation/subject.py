"""The simulated population: a :class:`Subject` is a strategy plus a seeded draw of human variety.

Walking and reaching speeds, pauses, hesitations, where they stand, the corner order, a rollback (picks something
up and puts it back), standing close to the robot while it moves, an occasional mistake (pulling the panel back
from the cup once) and, on request, an intrusion into the robot's path. The same ``Subject.draw(index, seed)``
always gives the same person; the worker engine (:mod:`sim.panel_installation.worker`) acts them out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from sim.panel_installation.strategy import STRATEGIES

CORNER_ORDERS: tuple[tuple[str, ...], ...] = tuple(
    tuple(ring[(start + k * d) % 4] for k in range(4))
    for ring in (("tl", "tr", "br", "bl"),) for start in range(4) for d in (1, -1)
)
"""Corner orders going round the panel's edges (no diagonals across the cup)."""


@dataclass(frozen=True)
class Subject:
    """One simulated person: a strategy and their human variety (all drawn from ``(index, seed)``)."""

    index: int
    seed: int
    strategy: str
    walk_speed: float = 1.2
    reach_speed: float = 0.8
    pause: float = 0.4
    """Typical pause (s) between actions."""
    hesitation: float = 0.0
    """Probability of an extra 0.5–2 s hesitation before a step."""
    corner_order: tuple[str, ...] = ("tl", "tr", "br", "bl")
    offsets: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    """Per place, where this person stands relative to the task's place (dx, dy)."""
    rollback: str | None = None
    """``gun`` or ``panel``: picks it up the first time, puts it back and picks it again."""
    stand_close: bool = False
    """Walks to the nailing place while the robot still moves (does not wait for it)."""
    mistake: bool = False
    """Pulls the panel back from the cup once before presenting it again."""
    reaction_delay: float = 0.5
    """The operator's reaction delay (s) when this subject is demonstrated."""
    primitives: bool = False
    """The operator calls the primitive skills one by one for position/reposition."""
    intrude_during: str | None = None
    """A robot behaviour (``position``, ``reposition``, ... as reported by ``Episode.behaviour_started``): once,
    ``intrude_delay`` s after the robot starts it, the worker drops what they are doing, walks ``intrude_route``
    into the robot's path, stands there ``intrude_for`` s, walks back the same way and carries on."""
    intrude_for: float = 3.0
    intrude_delay: float = 0.3
    intrude_route: tuple[str, ...] = ("pre_present", "intrude")
    """Task places walked in order (``intrude`` and ``nail`` are relative to the current slot)."""

    @classmethod
    def draw(cls, index: int, seed: int = 0, strategy: str | None = None) -> Subject:
        """The subject ``index`` of the population with seed ``seed``; same arguments, same subject."""
        if index < 0:
            raise ValueError(f"subject index must be >= 0, got {index}")
        rng = np.random.default_rng([index, seed, 7])
        name = strategy or STRATEGIES[index % len(STRATEGIES)]
        offsets = {place: (float(rng.uniform(-0.06, 0.06)), float(rng.uniform(-0.08, 0.08)))
                   for place in ("table", "gun", "present", "nail", "watch")}
        offsets["present"] = (float(rng.uniform(-0.03, 0.03)), offsets["present"][1] * 0.5)
        roll = rng.uniform()
        return cls(
            index=index, seed=seed, strategy=name,
            walk_speed=float(rng.uniform(1.0, 1.5)), reach_speed=float(rng.uniform(0.6, 1.0)),
            pause=float(rng.uniform(0.2, 0.9)), hesitation=float(rng.choice([0.0, 0.0, 0.1, 0.25])),
            corner_order=CORNER_ORDERS[int(rng.integers(len(CORNER_ORDERS)))], offsets=offsets,
            rollback=("gun" if roll < 0.15 else "panel" if roll < 0.25 else None),
            stand_close=bool(rng.uniform() < 0.15), mistake=bool(rng.uniform() < 0.1),
            reaction_delay=float(rng.uniform(0.3, 1.0)), primitives=bool(rng.uniform() < 0.15),
        )

    def on_drop_variant(self, variants: Sequence[str]) -> str:
        """Which of a strategy's ``on_drop`` variants this person uses: drawn from ``(index, seed)`` by a stream of
        its own (no other draw of the subject or of the worker changes)."""
        if not variants:
            raise ValueError("a strategy without on_drop variants has none to choose from")
        return variants[int(np.random.default_rng([self.index, self.seed, 13]).integers(len(variants)))]

    def with_overrides(self, **changes: Any) -> Subject:
        """This subject with some parameters replaced (checked), e.g.
        ``Subject.draw(0, 1).plain().with_overrides(intrude_during="position", intrude_for=3.0)``."""
        known = {f.name for f in fields(self)} - {"index", "seed"}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise ValueError(f"unknown subject parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        if "intrude_route" in changes:
            changes["intrude_route"] = tuple(changes["intrude_route"])
        out = replace(self, **changes)
        if out.intrude_for < 0 or out.intrude_delay < 0:
            raise ValueError("intrude_for and intrude_delay must be >= 0 seconds")
        if out.intrude_during is not None and (not isinstance(out.intrude_during, str) or not out.intrude_route):
            raise ValueError("intrude_during must be a behaviour name and intrude_route a non-empty list of places")
        return out

    @classmethod
    def intruder(cls, index: int = 0, seed: int = 0, during: str = "position", seconds: float = 3.0,
                 strategy: str | None = None) -> Subject:
        """Preset: the plain subject ``index`` who walks into the robot's path once while it performs ``during``
        and stands there ``seconds``."""
        return cls.draw(index, seed, strategy).plain().with_overrides(intrude_during=during, intrude_for=seconds)

    def plain(self) -> Subject:
        """This subject without rollbacks, mistakes, hesitation or standing close (a clean demonstration)."""
        return replace(self, rollback=None, mistake=False, hesitation=0.0, stand_close=False, primitives=False)

    def describe(self) -> dict[str, Any]:
        """JSON-ready parameters (written into recording headers)."""
        return {"index": self.index, "seed": self.seed, "strategy": self.strategy,
                "walk_speed": round(self.walk_speed, 3), "reach_speed": round(self.reach_speed, 3),
                "pause": round(self.pause, 3), "hesitation": self.hesitation, "corner_order": list(self.corner_order),
                "rollback": self.rollback, "stand_close": self.stand_close, "mistake": self.mistake,
                "reaction_delay": round(self.reaction_delay, 3), "primitives": self.primitives,
                **({"intrude_during": self.intrude_during, "intrude_for": self.intrude_for,
                    "intrude_delay": self.intrude_delay, "intrude_route": list(self.intrude_route)}
                   if self.intrude_during else {})}
