"""Which relations the robot can perceive (R_p) and which it cannot (R_u), from YAML (paper section 3.3.1).

```yaml
perceptible:
  - relation: contact            # every contact the camera sees
  - relation: attached           # the force sensor tells robot-panel attachment
    between: [robot, panel]      # entity types, holder first for kinematic relations
```

A relation not listed, or listed for other types, is undetectable (in R_u): its absence from an observation
neither confirms nor refutes a state.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass

from executive.problems import FileProblems, Problems, brief
from executive.yamlfile import YamlFileError, line_of, load_yaml, unknown_keys


class ObservabilityError(FileProblems):
    """A perception file that cannot be used; ``problems`` holds one ``FILE:LINE: ...`` line per problem."""

    what = "perception file"


@dataclass(frozen=True)
class PerceptibleRule:
    relation: str
    between: tuple[str, str] | None = None

    def covers(self, rtype: str, type_a: str, type_b: str) -> bool:
        if rtype != self.relation:
            return False
        if self.between is None:
            return True
        return (type_a, type_b) == self.between or (type_b, type_a) == self.between


@dataclass(frozen=True)
class Observability:
    rules: tuple[PerceptibleRule, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_answers", {})  # (relation, type, type) -> perceptible: the rules never change

    @classmethod
    def everything(cls, relation_types: Iterable[str]) -> Observability:
        """Perfect perception: every relation perceptible (R_u empty)."""
        return cls(tuple(PerceptibleRule(r) for r in relation_types))

    def perceptible(self, rtype: str, type_a: str, type_b: str) -> bool:
        answers: dict[tuple[str, str, str], bool] = self._answers  # type: ignore[attr-defined]
        key = (rtype, type_a, type_b)
        found = answers.get(key)
        if found is None:
            found = answers[key] = any(rule.covers(rtype, type_a, type_b) for rule in self.rules)
        return found


def load_observability(path: str | os.PathLike[str]) -> Observability:
    """Read a perception file; raises :class:`ObservabilityError` listing every problem as ``FILE:LINE: ...``."""
    try:
        raw = load_yaml(path)
    except YamlFileError as err:
        raise ObservabilityError(path, err.problems) from err
    problems = Problems(path)
    if not isinstance(raw, dict) or not isinstance(raw.get("perceptible"), list):
        line = line_of(raw, "perceptible") if isinstance(raw, dict) else max(line_of(raw), 1)
        problems.note(line, "perceptible: expected a list of {relation, between}")
        problems.raise_if_any(ObservabilityError, in_line_order=True)
    unknown_keys(raw, ("perceptible",), problems)
    rules: list[PerceptibleRule] = []
    items = raw["perceptible"]
    for i, item in enumerate(items):
        line = line_of(items, i)
        if not isinstance(item, dict) or not isinstance(item.get("relation"), str):
            problems.note(line, f"perceptible[{i}]: expected {{relation: NAME, between: [type, type]}}")
            continue
        unknown_keys(item, ("relation", "between"), problems, f"perceptible[{i}]")
        between = item.get("between")
        if between is not None and not (
            isinstance(between, list) and len(between) == 2 and all(isinstance(x, str) for x in between)
        ):
            problems.note(line, f"perceptible[{i}].between: expected two entity types, found {brief(between)}")
            continue
        rules.append(PerceptibleRule(item["relation"], (between[0], between[1]) if between else None))
    problems.raise_if_any(ObservabilityError, in_line_order=True)
    return Observability(tuple(rules))
