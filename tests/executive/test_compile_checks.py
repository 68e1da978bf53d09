"""What compiling a policy checks before it builds a tree: every skill a behaviour calls is in the catalogue, and
every call's goal fits the skill's goal keys (names, required ones, types), each error naming the policy file's line,
the behaviour, and what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest

from executive.catalogue import GoalKey, SkillInfo, StaticCatalogue
from executive.compiler import SkillCallError, compile_tree
from executive.esec import ESECModel, SkillCall, Transition
from executive.policy import load_policy
from skills.registry import SkillRegistry

ROOT = Path(__file__).resolve().parents[2]
PANEL = ROOT / "policies" / "panel_installation" / "policy.yaml"
SHIPPED = sorted(ROOT.glob("policies/*/*.yaml")) + sorted(ROOT.glob("examples/*/*/policy/policy.yaml"))
SKILLS = SkillRegistry()
KNOWN = ", ".join(SKILLS.names())
POSITION_CALL = "    behaviour: position\n    calls:\n    - name: position\n      params:\n        slot: 0\n"


@pytest.mark.parametrize("path", [p for p in SHIPPED if p.name not in ("guards.yaml", "perception.yaml")],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_the_shipped_policies_fit_the_installed_skills(path: Path) -> None:
    for model in load_policy(path).models:
        compiled = compile_tree(model, None, skills=SKILLS, robot_model="mobile_manipulator")
        assert {n.name for n in compiled.root.iterate()} >= {f"{b}()" for b in model.behaviours}


@pytest.mark.parametrize("call, message", [
    ("    behaviour: carry\n    calls:\n    - name: carry\n      params:\n        slot: 0\n",
     f"behaviour 'carry' (transition t7) calls an unknown skill 'carry'; known skills: {KNOWN}"),
    ("    behaviour: position\n    calls:\n    - name: position\n      params:\n        slot: 0\n        speed: 2\n",
     "behaviour 'position' (transition t7): goal key 'speed' is not one skill 'position' takes; expected keys: slot"),
    ("    behaviour: position\n    calls:\n    - name: position\n      params: {}\n",
     "behaviour 'position' (transition t7): goal key 'slot' is missing; skill 'position' needs it (expected keys: "
     "slot)"),
    ("    behaviour: position\n    calls:\n    - name: position\n      params:\n        slot: first\n",
     "behaviour 'position' (transition t7): goal key 'slot' of skill 'position': expected int, found 'first' (str)"),
    ("    behaviour: position\n    calls:\n    - name: position\n      params:\n        slot: true\n",
     "behaviour 'position' (transition t7): goal key 'slot' of skill 'position': expected int, found True (bool)"),
], ids=["unknown skill", "unknown goal key", "missing goal key", "wrong type", "a bool is not an int"])
def test_a_call_that_does_not_fit_its_skill_does_not_compile(tmp_path: Path, call: str, message: str) -> None:
    text = PANEL.read_text()
    assert text.count(POSITION_CALL) == 1
    path = tmp_path / "policy.yaml"
    path.write_text(text.replace(POSITION_CALL, call))
    line = 1 + text[:text.index(POSITION_CALL)].count("\n") + 2  # the line of "- name:"
    with pytest.raises(SkillCallError) as err:
        compile_tree(load_policy(path).model(), None, skills=SKILLS)
    assert err.value.problems == [f"{path}:{line}: {message}"]
    assert str(err.value) == f"{path}:{line}: {message}"


WAVE = SkillInfo("wave", frozenset({"arm"}), frozenset({"hand", "times"}), "wave a hand",
                 {"hand": GoalKey((str,)), "times": GoalKey((int,), required=False)})
NOD = SkillInfo("nod", frozenset(), frozenset({"depth"}))
"""A skill whose catalogue knows its goal key but not its type, nor whether it is required."""
WAIT = SkillInfo("wait", frozenset(), frozenset())
"""A skill named as the decision to wait: a behaviour of that name could not be told from waiting."""


def _model_calling(*calls: SkillCall) -> ESECModel:
    """The shipped panel policy with its first robot transition calling ``calls`` instead."""
    model = load_policy(PANEL).model()
    first = model.robot_transitions[0]
    model.transitions = [Transition(t.id, t.source, t.target, calls, t.guard, t.provenance, t.seen, t.dwell)
                         if t is first else t for t in model.transitions]
    return model


@pytest.mark.parametrize("calls, problems", [
    ((SkillCall("wave", {"hand": "left"}),), []),
    ((SkillCall("wave", {"hand": "left", "times": 3}),), []),
    ((SkillCall("nod", {"depth": "deep"}), SkillCall("nod", {})), []),
    ((SkillCall("wave", {"times": 2.5}),),
     ["goal key 'hand' is missing; skill 'wave' needs it (expected keys: hand, times)",
      "goal key 'times' of skill 'wave': expected int, found 2.5 (float)"]),
    ((SkillCall("wave", {"hand": "left", "arm": 1}), SkillCall("nod", {"deep": 1})),
     ["goal key 'arm' is not one skill 'wave' takes; expected keys: hand, times",
      "goal key 'deep' is not one skill 'nod' takes; expected keys: depth"]),
    ((SkillCall("wait", {}),), ["the name is the decision to wait; expected another name for a behaviour"]),
], ids=["required only", "with the optional key", "untyped and optional", "missing and wrong type",
        "every unknown key of every call", "a behaviour named wait"])
def test_every_problem_of_a_model_made_in_memory_is_listed(calls: tuple[SkillCall, ...],
                                                           problems: list[str]) -> None:
    model = _model_calling(*calls)
    behaviour = model.robot_transitions[0].behaviour
    skills = StaticCatalogue([WAVE, NOD, WAIT] + [SKILLS.info(n) for n in SKILLS.names()])
    if not problems:
        compiled = compile_tree(model, None, skills=skills)
        assert f"{behaviour}()" in {n.name for n in compiled.root.iterate()}
        return
    with pytest.raises(SkillCallError) as err:
        compile_tree(model, None, skills=skills)
    where = f"policy model {model.name!r}: behaviour {behaviour!r} (transition {model.robot_transitions[0].id})"
    assert err.value.problems == [f"{where}: {p}" for p in problems]


def test_a_catalogue_declares_only_the_goal_keys_it_names() -> None:
    with pytest.raises(ValueError, match=r"skill 'wave': goal \['arm'\] not among its goal keys \['hand'\]"):
        SkillInfo("wave", frozenset(), frozenset({"hand"}), "", {"arm": GoalKey((str,))})
    with pytest.raises(ValueError, match=r"a goal key's types are one or more types, found \(\)"):
        GoalKey(())
