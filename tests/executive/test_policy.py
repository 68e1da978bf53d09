import re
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
        ("  - id: t0", "  - id: t0\n    colour: red", "transitions[0]: unknown key 'colour'; expected one of added, "),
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


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [  # well-formed YAML with values of the wrong type or range: problems, never a TypeError or OverflowError
        ("first_seen: 0.0", "first_seen: []", "states.s0.first_seen: expected a finite number of seconds, found []"),
        ("first_seen: 0.0", "first_seen: .inf", "first_seen: expected a finite number of seconds, found Infinity"),
        ("parent: null", "parent: []", "states.s0.parent: expected a state id or null, found []"),
        ("- [attached, robot, panel_0]", "- [attached, robot, robot]", "expected two different entities, found robot"),
        ("first_seen: 0.0", "first_seen: 1" + "0" * 309, "YAML value: !!int: expected an integer smaller than 2**63"),
        ("first_seen: 0.0", "first_seen: " + "9" * 4301, "YAML value: !!int: expected an integer of at most 1000"),
        ("first_seen: 0.0", "first_seen: !!int x", 'YAML value: !!int: expected an integer, found "x"'),
        ("first_seen: 0.0", "first_seen: !!bool maybe", 'YAML value: !!bool: expected true or false, found "maybe"'),
        ("    provenance:\n", "    provenance: {t: soon}\n    was:\n", "provenance.t: expected a finite number"),
        ("      category: agent", "      category: agent\n      3: x", ""),
    ],
)
def test_values_of_a_wrong_type_or_range_are_problems_at_their_line(policy_file: Path, old: str, new: str,
                                                                   expected: str) -> None:
    text = policy_file.read_text()
    assert old in text
    bad = policy_file.with_name("bad.yaml")
    bad.write_text(text.replace(old, new, 1))
    line = text[:text.index(old)].count("\n") + 1
    try:
        load_policy(bad)
    except PolicyError as err:
        assert any(p.startswith(f"{bad}:") and expected in p for p in err.problems), err.problems
        assert any(p.startswith(f"{bad}:{line}:") or p.startswith(f"{bad}:{line + 1}:") for p in err.problems)
    else:
        assert not expected


def test_undecodable_bytes_and_deep_nesting_name_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"format: wrc-policy/1\nmodels: \xff\n")
    with pytest.raises(PolicyError, match=r"bad.yaml:2:9: not UTF-8 text: byte 0xff at byte offset 29"):
        load_policy(bad)
    bad.write_text("format: wrc-policy/1\nmodels: " + "[" * 1000)
    with pytest.raises(PolicyError, match=r"bad.yaml:2:\d+: YAML syntax: nested deeper than 100 levels"):
        load_policy(bad)
    bad.write_text("format: wrc-policy/1\nmodels:\n  - 3\n")
    with pytest.raises(PolicyError, match=r"bad.yaml:3: models\[0\]\.: expected a model mapping, found 3"):
        load_policy(bad)


def test_yaml_syntax_errors_name_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: wrc-policy/1\nmodels: [\n")
    with pytest.raises(PolicyError, match=r"bad.yaml:3:1: YAML syntax"):
        load_policy(bad)


def test_saving_is_atomic(policy_file: Path) -> None:
    before = policy_file.read_text()
    policy = load_policy(policy_file)
    policy.models[0].states.clear()  # an inconsistent policy: dumping fails before the file is touched
    with pytest.raises(KeyError):
        save_policy(policy, policy_file)
    assert policy_file.read_text() == before
    assert dump_policy(load_policy(policy_file)) == before


ROOT = Path(__file__).resolve().parents[2]
_DOC_PATH = re.compile(r"\bdocs/[\w./-]+\.md\b")


def _shipped_policies() -> list[Path]:
    """Every policy file in the repository: ``policies/`` and the examples' packages."""
    found = [p for pattern in ("policies/**/*.yaml", "examples/**/*.yaml") for p in sorted(ROOT.glob(pattern))
             if "format: wrc-policy/" in p.read_text(encoding="utf-8")]
    assert found, f"no policy files under {ROOT}"
    return found


def _header(text: str) -> str:
    return "".join(line + "\n" for line in text.splitlines() if line.startswith("#"))


@pytest.mark.parametrize("policy", _shipped_policies(), ids=lambda p: str(p.relative_to(ROOT)))
def test_a_shipped_policy_header_names_docs_that_exist(policy: Path) -> None:
    named = _DOC_PATH.findall(_header(policy.read_text(encoding="utf-8")))
    assert named, f"{policy}: its header names no docs/*.md"
    assert [d for d in named if not (ROOT / d).is_file()] == []


def test_the_written_header_names_docs_that_exist(policy_file: Path) -> None:
    named = _DOC_PATH.findall(_header(policy_file.read_text(encoding="utf-8")))
    assert named == ["docs/policy-format.md"]
    assert [d for d in named if not (ROOT / d).is_file()] == []
