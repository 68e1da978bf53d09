"""Faults the world injects for the fault suite (``experiments/faults.yaml``): what breaks, during which robot
behaviour, when and for how long.

``suction_loss``  the vacuum fails ``after`` s into the behaviour, for ``seconds`` (the cup lets go of what it holds
                  and cannot grip meanwhile)
``blackout``      the camera sees nothing from ``after`` s into the behaviour, for ``seconds`` (the force sensor
                  and the separation sensors go on: they are other devices)
``unreachable``   the behaviour's skills cannot reach their goals: every named location and arm configuration lies
                  outside the robot's joint limits for them, so they fail at the start, saying why

A fault is triggered by the behaviour's first start (``Episode.behaviour_started``: a skill name, or ``a+b`` for a
combined behaviour, which any part matches). Everything injected is logged in ``FaultInjector.log``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robot_models.model import RobotModel

KINDS = ("suction_loss", "blackout", "unreachable")


@dataclass(frozen=True)
class Fault:
    kind: str
    during: str
    """The robot behaviour (skill name) whose first start triggers the fault."""
    after: float = 0.5
    seconds: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown fault kind {self.kind!r}; expected one of {', '.join(KINDS)}")
        if not self.during:
            raise ValueError("a fault needs 'during': the robot behaviour that triggers it")
        if self.after < 0 or self.seconds < 0:
            raise ValueError(f"fault {self.kind}: after and seconds must be >= 0, got {self.after}, {self.seconds}")

    def triggered_by(self, behaviour: str) -> bool:
        return self.during == behaviour or self.during in behaviour.split("+")

    @classmethod
    def parse(cls, text: str) -> Fault:
        """From the command line's ``KIND:DURING[:AFTER[:SECONDS]]`` (``suction_loss:position:2.0``); raises
        ValueError naming the text and what was expected."""
        parts = text.split(":")
        if not 2 <= len(parts) <= 4 or not all(parts):
            raise ValueError(f"fault {text!r}: expected KIND:DURING[:AFTER[:SECONDS]] (for example "
                             f"suction_loss:position:2.0), kinds: {', '.join(KINDS)}")
        numbers = []
        for name, value in zip(("AFTER", "SECONDS"), parts[2:]):
            try:
                numbers.append(float(value))
            except ValueError:
                raise ValueError(f"fault {text!r}: {name} must be seconds (a number), got {value!r}") from None
        return cls(parts[0], parts[1], *numbers)

    def describe(self) -> dict[str, Any]:
        """The fault as a job or header mapping (``from_mapping`` reads it back)."""
        return {"kind": self.kind, "during": self.during, "after": self.after, "seconds": self.seconds}

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Fault:
        """From a job or config mapping: kind, during, after, seconds (``for`` is accepted for ``seconds``)."""
        seconds = data.get("seconds", data.get("for", 1.0))
        return cls(str(data["kind"]), str(data["during"]), float(data.get("after", 0.5)), float(seconds))


@dataclass
class FaultInjector:
    """The faults of one episode, their windows once triggered, and what was injected."""

    faults: tuple[Fault, ...] = ()
    windows: dict[int, tuple[float, float]] = field(default_factory=dict)
    log: list[dict[str, Any]] = field(default_factory=list)

    @classmethod
    def of(cls, faults: Iterable[Fault | Mapping[str, Any]]) -> FaultInjector:
        return cls(tuple(f if isinstance(f, Fault) else Fault.from_mapping(f) for f in faults))

    def behaviour_started(self, t: float, behaviour: str) -> None:
        for i, fault in enumerate(self.faults):
            if i not in self.windows and fault.kind != "unreachable" and fault.triggered_by(behaviour):
                start = t + fault.after
                self.windows[i] = (start, start + fault.seconds)
                self.log.append({"t": round(start, 3), "fault": fault.kind, "during": behaviour,
                                 "seconds": fault.seconds})

    def active(self, kind: str, t: float) -> bool:
        """Whether a fault of ``kind`` is on at time ``t``."""
        return any(self.faults[i].kind == kind and start <= t < end for i, (start, end) in self.windows.items())

    def unreachable_for(self, skill: str) -> bool:
        return any(f.kind == "unreachable" and f.triggered_by(skill) for f in self.faults)


def out_of_reach(model: RobotModel) -> RobotModel:
    """``model`` with every named location and arm configuration moved past the joint limits (a goal no skill can
    reach: the ``unreachable`` fault)."""
    span = float(np.max(model.position_upper - model.position_lower)) + 10.0
    locations = {k: (v[0] + span, v[1], v[2]) for k, v in model.locations.items()}
    configurations = {k: np.asarray(v, float) + span for k, v in model.configurations.items()}
    return replace(model, locations=locations, configurations=configurations)
