from pathlib import Path

import pytest

from executive.learning import learn
from executive.policy import PolicyError, dump_policy, load_policy, save_policy
from tests.demo_builder import write_demo


@pytest.fixture
def policy_file(tmp_path: Path) -> Path:
    policy, _ = learn([write_demo(tmp_path / "demo.jsonl")])
    path = tmp_path / "policy.yaml"
    save_policy(policy, path)
    return path


def test_round_trip_keeps_states_transitions_and_provenance(policy_file: Path) -> None:
    policy = load_policy(policy_file)
    model = policy.models[0]
    assert model.behaviours == ["grasp", "position", "release", "reposition"]
    again = tmp = policy_file.with_name("again.yaml")
    save_policy(policy, tmp)
    assert again.read_text() == policy_file.read_text()  # deterministic, diffable
    grasp = next(t for t in model.robot_transitions if t.behaviour == "grasp")
    assert grasp.provenance.recording.endswith("demo.jsonl") and grasp.provenance.t == pytest.approx(4.5)


def test_the_file_reads_like_the_policy(policy_file: Path) -> None:
    text = policy_file.read_text()
    assert "behaviour: grasp" in text and "- [attached, robot, panel_0]" in text


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("format: wrc-policy/1", "format: wrc-policy/9", ':3: format: expected "wrc-policy/1", found wrc-policy/9'),
        ("- [attached, robot, panel_0]", "- [glued, robot, panel_0]", "expected a declared relation type, found glued"),
        ("- [attached, robot, panel_0]", "- [attached, robot, panel_9]", "expected declared entities, found panel_9"),
        ("behaviour: grasp", "behaviour: grab", "expected 'grasp' (the calls joined by '+'), found grab"),
        ("  initial: s0", "  initial: s99", "initial: expected a declared state, found s99"),
        ("      category: agent", "      category: robotic", "expected one of agent, movable, static"),
        ("  - id: t0", "  - id: t0\n    colour: red", "transitions[0].colour: expected one of"),
    ],
)
def test_a_bad_policy_names_the_line_and_field(policy_file: Path, old: str, new: str, expected: str) -> None:
    text = policy_file.read_text()
    assert old in text
    bad = policy_file.with_name("bad.yaml")
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(PolicyError) as info:
        load_policy(bad)
    assert any(expected in p for p in info.value.problems), info.value.problems
    assert all(p.startswith(f"{bad}:") for p in info.value.problems)


def test_yaml_syntax_errors_name_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: wrc-policy/1\nmodels: [\n")
    with pytest.raises(PolicyError, match=r"bad.yaml:\d+: YAML syntax"):
        load_policy(bad)


def test_saving_is_atomic(policy_file: Path) -> None:
    before = policy_file.read_text()
    policy = load_policy(policy_file)
    policy.models[0].states.clear()  # an inconsistent policy: dumping fails before the file is touched
    with pytest.raises(KeyError):
        save_policy(policy, policy_file)
    assert policy_file.read_text() == before
    assert dump_policy(load_policy(policy_file)) == before
