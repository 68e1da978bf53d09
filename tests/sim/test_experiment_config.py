"""Experiment configs: the shipped ones load, and every problem of a bad one is named with FILE:LINE."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.experiment.config import ATTEMPT_SEED_STEP, Config, ConfigError, load_config
from sim.experiment.runner import groups_of

ROOT = Path(__file__).resolve().parents[2]

GOOD = """\
name: t
demonstrations:
  - subjects: 0..1
    seeds: [1, 2]
evaluations:
  - name: own
    subjects: demonstrator
    seed_offset: 10
    attempts: 2
  - name: new
    policies: representative
    subjects: [5, 6, 7]
    seed_start: 100
    strategy: [panel_first, two_then_two]
task: panel_installation
"""


def write(tmp_path: Path, text: str, name: str = "c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["paper", "smoke"])
def test_shipped_configs_load(name: str) -> None:
    config = load_config(ROOT / "experiments" / f"{name}.yaml")
    assert config.name == name
    assert config.hash and len(config.hash) == 16
    assert config.demonstrations


def test_paper_config_is_the_papers_protocol() -> None:
    config = load_config(ROOT / "experiments" / "paper.yaml")
    assert len(config.demonstrations) == 20
    assert sorted({d.subject for d in config.demonstrations}) == list(range(10))
    own, new, four = config.evaluations
    assert own.subjects is None and own.seed_offset == 400 and own.attempts == 3
    assert new.policies == "representative" and new.subjects == tuple(range(10, 30))
    assert four.panels == 4 and four.subjects == (30, 31, 32, 33)
    groups = groups_of(own, [d.id for d in config.demonstrations], config)
    assert [(g.subject, g.seed) for g in groups[:2]] == [(0, 500), (0, 501)]
    assert [g.seed for g in groups_of(new, ["x"], config)][:3] == [900, 901, 902]


def test_expansion_and_hash(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, GOOD))
    assert [d.id for d in config.demonstrations] == ["s00_seed1", "s00_seed2", "s01_seed1", "s01_seed2"]
    new = config.evaluations[1]
    groups = groups_of(new, ["s00_seed1"], config)
    assert len(groups) == 6  # 3 subjects x 2 strategies
    assert {Path(str(g.strategy)).stem for g in groups} == {"panel_first", "two_then_two"}
    assert groups[0].key(1) == "new/s00_seed1/s5/seed100/panel_first/a1"
    assert load_config(write(tmp_path, GOOD)).hash == config.hash
    changed = load_config(write(tmp_path, GOOD.replace("seed_start: 100", "seed_start: 101"), "d.yaml"))
    assert changed.hash != config.hash


def test_strategy_path_is_relative_to_the_config_and_part_of_the_hash(tmp_path: Path) -> None:
    strategy = (ROOT / "sim" / "panel_installation" / "strategies" / "panel_first.yaml").read_text(encoding="utf-8")
    (tmp_path / "mine.yaml").write_text(strategy.replace("name: panel_first", "name: mine"), encoding="utf-8")
    text = GOOD.replace("strategy: [panel_first, two_then_two]", "strategy: mine.yaml")
    config = load_config(write(tmp_path, text))
    assert config.evaluations[1].strategies == (str(tmp_path / "mine.yaml"),)
    before = config.hash
    (tmp_path / "mine.yaml").write_text(strategy.replace("pause", "pause").replace("nail: 4", "nail: 4\n  - pause: 1"),
                                        encoding="utf-8")
    assert load_config(write(tmp_path, text)).hash != before


@pytest.mark.parametrize("old, new, expected", [
    ("subjects: 0..1", "subjects: 1..0", "c.yaml:3: demonstrations[0].subjects: expected a range"),
    ("seeds: [1, 2]", "seeds: [1, x]", "c.yaml:4: demonstrations[0].seeds: expected a seed or a non-empty list"),
    ("attempts: 2", "attempts: 0", "c.yaml:9: evaluations.own.attempts: expected an integer in 1..10, found 0"),
    ("seed_start: 100", "seed_start: 100\n    seeds: [3]", "evaluations.new: expected exactly one of seeds"),
    ("strategy: [panel_first, two_then_two]", "strategy: [panel_frist]",
     "c.yaml:14: evaluations.new.strategy: unknown strategy 'panel_frist' (did you mean 'panel_first'?); known: "),
    ("strategy: [panel_first, two_then_two]", "strategy: missing.yaml",
     "c.yaml:14: evaluations.new.strategy: strategy file "),
    ("    seed_start: 100", "    seed_start: 100\n    panels: 5", "c.yaml:14: evaluations.new.panels: expected an integer in 1..4"),
    ("    seed_start: 100", "    seed_start: 100\n    camera: fisheye", "evaluations.new.camera: expected one of segmentation, frustum"),
    ("    seed_start: 100", "    seed_start: 100\n    noise: {miss: 2}", "evaluations.new.noise.miss: expected a number in [0.0, 1.0]"),
    ("    seed_start: 100", "    seed_start: 100\n    noise: {false: 0.1}", "evaluations.new.noise: unknown key false; expected one of miss, false_contact"),
    ("    seed_start: 100", "    seed_start: 100\n    noise: {miss: 0.05, false_contact: 0.02}", None),
    ("    seed_start: 100", "    seed_start: 100\n    intruder: {for: 3}", "evaluations.new.intruder.during: expected a robot behaviour"),
    ("    seed_start: 100", "    seed_start: 100\n    overrides: {walk_sped: 1.0}", "evaluations.new.overrides: expected parameters of a worker subject: "),
    ("    seed_start: 100", "    seed_start: 100\n    colour: red", "c.yaml:14: evaluations.new: unknown key 'colour'; expected one of name, "),
    ("name: t", "name: t\nguards: nowhere.yaml", "c.yaml:2: guards: expected shipped or none or an existing file"),
    ("name: t", "name: t\nrepresentative: best", "representative: expected first_feasible or most_successful or a policy id"),
    ("policies: representative", "policies: [nope]", "evaluations.new.policies: expected policy ids of this config"),
    ("seed_offset: 10", "seed_start: 10", None),
])
def test_problems_name_file_line_and_field(tmp_path: Path, old: str, new: str, expected: str | None) -> None:
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    if expected is None:
        load_config(path)
        return
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert any(expected in p for p in info.value.problems), info.value.problems
    assert all(p.startswith(str(path)) for p in info.value.problems)


@pytest.mark.parametrize("faults, expected", [
    ("[{kind: blackout, during: grasp, for: 1.0}]", None),
    ("[{kind: quake, during: grasp}]",
     "c.yaml:14: evaluations.new.faults[0].kind: expected one of suction_loss, blackout, unreachable, found"),
    ("[{kind: blackout}]", "evaluations.new.faults[0].during: expected a robot behaviour name"),
    ("[{kind: blackout, during: grasp, for: -1}]", "evaluations.new.faults[0].for: expected a number"),
    ("blackout", "evaluations.new.faults: expected a list of faults"),
])
def test_fault_problems_name_file_line_and_field(tmp_path: Path, faults: str, expected: str | None) -> None:
    path = write(tmp_path, GOOD.replace("    seed_start: 100", f"    seed_start: 100\n    faults: {faults}", 1))
    if expected is None:
        assert load_config(path).evaluations[1].faults == ({"kind": "blackout", "during": "grasp", "after": 0.5,
                                                            "seconds": 1.0},)
        return
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert any(expected in p for p in info.value.problems), info.value.problems


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    text = GOOD.replace("attempts: 2", "attempts: -1").replace("seed_start: 100", "seed_start: x")
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, text))
    assert len(info.value.problems) == 2


@pytest.mark.parametrize("text, expected", [
    ("", "the top level: expected a mapping"),
    ("name: [", "YAML syntax"),
    ("name: x\n", "demonstrations: expected this key"),
    ("name: x\n", "c.yaml:1: task: expected this key (it is required): a task YAML path or a shipped task name, one "
                  "of box_handover, panel_installation, window_installation"),
    ("name: x\ntask: panels\n", "c.yaml:2: task: no task 'panels': it is named 'panel_installation'"),
])
def test_malformed_files(tmp_path: Path, text: str, expected: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, text))
    assert expected in str(info.value)


def test_policies_given_as_files_need_no_demonstrations(tmp_path: Path) -> None:
    text = """\
name: files
policies:
  files:
    mine: shipped
evaluations:
  - {name: some, policies: [mine], subjects: 0..2, seed_start: 5}
task: panel_installation
"""
    config = load_config(write(tmp_path, text))
    assert config.demonstrations == ()
    assert config.policy_ids() == ["mine"]
    assert Path(config.files["mine"]).name == "policy.yaml"
    bad = text.replace("mine: shipped", "mine: nowhere.yaml")
    with pytest.raises(ConfigError, match=r"c.yaml:4: policies.files.mine: expected shipped or an existing file"):
        load_config(write(tmp_path, bad))


def test_the_braking_config_runs_each_stop_level_as_its_own_set() -> None:
    config = load_config(ROOT / "experiments" / "braking.yaml")
    assert [(e.name, dict(e.robot or {})) for e in config.evaluations] == [
        ("stop_x1", {"stop_limits_scale": 1.0}), ("stop_x1_1", {"stop_limits_scale": 1.1}),
        ("stop_x1_2", {"stop_limits_scale": 1.2})]
    assert all(e.subjects == tuple(range(100, 140)) and e.seed_start == 3000 for e in config.evaluations)


ROBOT_GOOD = GOOD.replace("evaluations:\n", "robot: {stop_limits_scale: 1.1}\nevaluations:\n").replace(
    "    seed_start: 100\n", "    seed_start: 100\n    robot: {stop_limits_scale: 1.2}\n")


def test_a_set_s_robot_override_wins_over_the_config_s(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, ROBOT_GOOD))
    assert [dict(e.robot or {}) for e in config.evaluations] == [{"stop_limits_scale": 1.1},
                                                                {"stop_limits_scale": 1.2}]
    assert load_config(write(tmp_path, GOOD, "plain.yaml")).evaluations[0].robot is None
    assert config.hash != load_config(write(tmp_path, GOOD, "plain.yaml")).hash


@pytest.mark.parametrize("old,new,expected", [
    ("stop_limits_scale: 1.1", "stop_limits_scale: 4.0",
     r"c.yaml:5: robot.stop_limits_scale: expected a scale whose stop limits are within the robot's braking bounds "
     r"\(`wrc robot check`\), found 4.0: .*robot.yaml: stop limits at 4x the motion limits: base_x stop_acceleration "
     r"2 m/s\^2 exceeds the (cup|tipping) bound 0 m/s\^2"),
    ("stop_limits_scale: 1.2", "stop_limits_scale: 1.3",
     r"c.yaml:\d+: evaluations.new.robot.stop_limits_scale: expected a scale whose stop limits are within .* found 1.3: "
     r".*base_x stop_acceleration 0.65 m/s\^2 exceeds the tipping bound 0.\d+ m/s\^2 \(ZMP outside the support"),
    ("stop_limits_scale: 1.1", "stop_limits_scale: 0.5", r"c.yaml:5: robot.stop_limits_scale: expected a number >= 1.0"),
    ("robot: {stop_limits_scale: 1.1}", "robot: {stop_scale: 2}",
     r"c.yaml:5: robot: unknown key 'stop_scale' \(did you mean 'stop_limits_scale'\?\)"),
    ("robot: {stop_limits_scale: 1.1}", "robot: 2", r"c.yaml:5: robot: expected a mapping, found 2"),
])
def test_robot_override_problems_name_file_line_field_and_bound(tmp_path: Path, old: str, new: str,
                                                                 expected: str) -> None:
    assert old in ROBOT_GOOD
    with pytest.raises(ConfigError, match=expected):
        load_config(write(tmp_path, ROBOT_GOOD.replace(old, new, 1)))


# -- the hold-out: its subjects, seeds and strategies are nobody else's -------------------------------------------

HOLDOUT = ("holdout.yaml", "holdout_window.yaml")
HOLDOUT_STRATEGIES = ROOT / "experiments" / "holdout" / "strategies"


def _episodes(config: Config) -> tuple[set[int], set[int], set[str]]:
    """The subjects, seeds (every attempt's) and strategy files of a config's evaluation episodes."""
    subjects: set[int] = set()
    seeds: set[int] = set()
    strategies: set[str] = set()
    for ev in config.episode_sets():
        policies = ["?"] if ev.subjects is not None else [d.id for d in config.demonstrations]
        for g in groups_of(ev, policies, config):
            subjects.add(g.subject)
            seeds.update(g.seed + ATTEMPT_SEED_STEP * attempt for attempt in range(ev.attempts))
            if g.strategy and g.strategy.endswith((".yaml", ".yml")):
                strategies.add(str(Path(g.strategy).resolve()))
    return subjects, seeds, strategies


def _used(config: Config) -> tuple[set[int], set[int], set[str]]:
    """Everything a config uses: its episodes' subjects, seeds and strategy files and its demonstrations'."""
    subjects, seeds, strategies = _episodes(config)
    for d in config.demonstrations:
        subjects.add(d.subject)
        seeds.add(d.seed)
        if d.strategy and d.strategy.endswith((".yaml", ".yml")):
            strategies.add(str(Path(d.strategy).resolve()))
    return subjects, seeds, strategies


def reused_by(holdout: Config, other: Config) -> list[str]:
    """What of the hold-out's episodes ``other`` uses too (subjects only within the panel task: a window trial is
    named by its seed alone); empty when nothing is shared."""
    subjects, seeds, strategies = _episodes(holdout)
    o_subjects, o_seeds, o_strategies = _used(other)
    out = []
    if holdout.scene == "panel_installation" and other.scene == "panel_installation" and subjects & o_subjects:
        out.append(f"subjects {sorted(subjects & o_subjects)[:5]}")
    if seeds & o_seeds:
        out.append(f"seeds {sorted(seeds & o_seeds)[:5]}")
    if strategies & o_strategies:
        out.append(f"strategies {sorted(Path(s).name for s in strategies & o_strategies)}")
    return out


def test_the_holdout_configs_load_with_the_merged_policy_and_their_own_strategies() -> None:
    from sim.panel_installation.strategy import load_strategy
    from sim.panel_installation.task import load_task

    panels, window = (load_config(ROOT / "experiments" / name) for name in HOLDOUT)
    assert (panels.scene, window.scene) == ("panel_installation", "window_installation")
    merged = load_config(ROOT / "experiments" / "merged.yaml")
    assert panels.demonstrations == merged.demonstrations and dict(panels.merged) == dict(merged.merged)
    assert panels.policy_ids() == ["all20"] and panels.representative == merged.representative
    assert {e.panels for e in panels.evaluations} == {1, 2, 4}
    assert 80 <= sum(len(groups_of(e, ["?"], panels)) for e in panels.evaluations) <= 120
    files = sorted(HOLDOUT_STRATEGIES.glob("*.yaml"))
    assert len(files) >= 6
    places = list(load_task("panel_installation").places)  # the config's own check does not know the task's places
    for path in files:
        load_strategy(path, places=places)
    used = _episodes(panels)[2]
    assert used == {str(p.resolve()) for p in files}, "every hold-out strategy runs in holdout.yaml, and only those"
    assert {e.strategies for e in panels.evaluations if "shipped" in e.name} == {(None,)}  # subject i: i % 3


@pytest.mark.parametrize("name", HOLDOUT)
def test_no_other_config_uses_the_holdout_s_subjects_seeds_or_strategies(name: str) -> None:
    holdout = load_config(ROOT / "experiments" / name)
    others = [p for p in sorted((ROOT / "experiments").glob("*.yaml")) if p.name not in HOLDOUT]
    assert len(others) >= 8
    reused = {p.name: why for p in others if (why := reused_by(holdout, load_config(p)))}
    assert not reused, f"{name} is the untouched hold-out; these configs reuse its episodes: {reused}"
    a, b = (_episodes(load_config(ROOT / "experiments" / n))[1] for n in HOLDOUT)
    assert not a & b


def test_a_config_reusing_a_holdout_subject_seed_or_strategy_is_caught(tmp_path: Path) -> None:
    holdout = load_config(ROOT / "experiments" / "holdout.yaml")
    strategy = HOLDOUT_STRATEGIES / "reloads_midway.yaml"
    clean = GOOD.replace("strategy: [panel_first, two_then_two]", "strategy: panel_first")
    assert reused_by(holdout, load_config(write(tmp_path, clean))) == []
    for old, new, what in [("subjects: [5, 6, 7]", "subjects: [5, 905]", "subjects [905]"),
                           ("seed_start: 100", "seed_start: 9000023", "seeds [9000023]"),
                           ("strategy: panel_first", f"strategy: {strategy}", "strategies ['reloads_midway.yaml']")]:
        assert reused_by(holdout, load_config(write(tmp_path, clean.replace(old, new), "r.yaml"))) == [what]


@pytest.mark.parametrize("faults, expected", [
    ("[{kind: suction_loss, during: position, after: 2.0, for: 0.5}]", None),
    ("[{kind: quake, during: grasp}]", "c.yaml:7: demonstrations[1].faults[0].kind: expected one of suction_loss"),
    ("suction_loss", "demonstrations[1].faults: expected a list of faults"),
])
def test_a_recovery_demonstration_names_its_faults(tmp_path: Path, faults: str, expected: str | None) -> None:
    text = GOOD.replace("    seeds: [1, 2]\n", f"    seeds: [1, 2]\n  - subjects: [2]\n    seeds: [3]\n"
                                               f"    faults: {faults}\n", 1)
    path = write(tmp_path, text)
    if expected is None:
        demos = load_config(path).demonstrations
        assert [d.faults for d in demos] == [()] * 4 + [({"kind": "suction_loss", "during": "position",
                                                           "after": 2.0, "seconds": 0.5},)]
        return
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert any(expected in p for p in info.value.problems), info.value.problems


# -- correction rounds (corrections:) ------------------------------------------------------------------------------

LOOP = """\
name: t
task: panel_installation
demonstrations:
  - subjects: 0..1
    seeds: [1, 2]
policies:
  each: false
  merged:
    both: all
corrections:
  policy: both
  takeover_after: 4.0
  rounds:
    - {subjects: 700..702, seed_start: 40000, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
    - {subjects: [703, 704], seed_start: 40010, strategy: two_then_two}
"""


def test_correction_rounds_are_evaluation_sets_of_the_round_s_policy(tmp_path: Path) -> None:
    from sim.panel_installation.takeover import DEFAULT_AFTER
    from sim.experiment.config import TAKEOVER_AFTER

    config = load_config(write(tmp_path, LOOP))
    loop = config.corrections
    assert loop is not None and config.evaluations == ()
    assert (loop.policy, loop.operator, loop.takeover_after) == ("both", "scripted", 4.0)
    first, second = loop.rounds
    assert (first.name, first.policies, first.subjects, first.attempts) == (
        "correction_round_0", ("both_r0",), (700, 701, 702), 1)
    assert first.faults == ({"kind": "suction_loss", "during": "position", "after": 2.0, "seconds": 0.5},)
    assert second.policies == ("both_r1",) and Path(str(second.strategies[0])).stem == "two_then_two"
    assert config.episode_sets() == (first, second)
    groups = groups_of(second, [loop.policy_of(1)], config)
    assert [g.key(0) for g in groups] == ["correction_round_1/both_r1/s703/seed40010/two_then_two/a0",
                                          "correction_round_1/both_r1/s704/seed40011/two_then_two/a0"]
    assert TAKEOVER_AFTER == DEFAULT_AFTER
    default = load_config(write(tmp_path, LOOP.replace("  takeover_after: 4.0\n", ""), "d.yaml"))
    assert default.corrections is not None and default.corrections.takeover_after == DEFAULT_AFTER


def test_correction_rounds_are_part_of_the_hash_only_when_present(tmp_path: Path) -> None:
    with_loop = load_config(write(tmp_path, LOOP))
    other = load_config(write(tmp_path, LOOP.replace("seed_start: 40010", "seed_start: 40020"), "o.yaml"))
    assert with_loop.hash != other.hash
    plain = LOOP.split("corrections:")[0] + "evaluations:\n  - {name: e, policies: [both], subjects: [5], seed_start: 9}\n"
    both = plain + LOOP[LOOP.index("corrections:"):]
    a, b = load_config(write(tmp_path, plain, "a.yaml")), load_config(write(tmp_path, both, "b.yaml"))
    assert a.corrections is None and b.corrections is not None and a.hash != b.hash


@pytest.mark.parametrize("old, new, expected", [
    ("  policy: both\n", "  policy: nope\n", "c.yaml:11: corrections.policy: expected a merged policy of this "
                                              "config (both), found 'nope'"),
    ("  policy: both\n", "", "c.yaml:11: corrections.policy: expected a merged policy of this config"),
    ("  takeover_after: 4.0", "  operator: interactive", "c.yaml:12: corrections.operator: expected one of scripted"),
    ("  takeover_after: 4.0", "  takeover_after: -1", "c.yaml:12: corrections.takeover_after: expected a number"),
    ("  takeover_after: 4.0", "  take_over_after: 4.0", "c.yaml:12: corrections: unknown key 'take_over_after' (did "
                                                       "you mean 'takeover_after'?); expected one of policy, operator, "
                                                       "takeover_after, rounds"),
    ("  rounds:\n", "  rounds: []\n  old_rounds:\n", "corrections.rounds: expected a non-empty list of rounds"),
    ("{subjects: [703, 704]", "{subjects: [702, 704]",
     "c.yaml:15: corrections.rounds[1].subjects: expected subjects no earlier round has, found '702 (round 0)'"),
    ("{subjects: [703, 704]", "{subjects: demonstrator",
     "corrections.rounds[1].subjects: expected new subjects (a range, an index or a list)"),
    ("{subjects: [703, 704]", "{policies: [both], subjects: [703, 704]",
     "c.yaml:15: corrections.rounds[1]: unknown key 'policies'; expected one of subjects, trials, seeds"),
    ("{subjects: [703, 704]", "{attempts: 2, subjects: [703, 704]", "corrections.rounds[1]: unknown key 'attempts'; "
                                                                   "expected one of "),
    ("for: 0.5}", "for: -0.5}", "c.yaml:14: corrections.rounds[0].faults[0].for: expected a number"),
    ("strategy: two_then_two", "strategy: two_then_tow", "c.yaml:15: corrections.rounds[1].strategy: unknown "
                                                         "strategy 'two_then_tow' (did you mean 'two_then_two'?)"),
    ("seed_start: 40010", "seed_start: 40010, seeds: [3]", "corrections.rounds[1]: expected exactly one of seeds"),
    ("  rounds:\n", "  rounds:\n    - 3\n", "c.yaml:14: corrections.rounds[0]: expected a mapping of an "
                                             "evaluation set's keys, found 3"),
    ("corrections:\n", "evaluations:\n  - {name: correction_round_1, policies: [both], subjects: [5], "
                       "seed_start: 9}\ncorrections:\n",
     "corrections.rounds[1]: expected no evaluation set named correction_round_1"),
    ("policies:\n", "evaluations: []\npolicies:\n", "evaluations: expected a non-empty list of evaluation sets"),
])
def test_correction_problems_name_file_line_and_field(tmp_path: Path, old: str, new: str, expected: str) -> None:
    assert old in LOOP
    path = write(tmp_path, LOOP.replace(old, new, 1))
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert any(expected in p for p in info.value.problems), info.value.problems
    assert all(p.startswith(str(path)) for p in info.value.problems)


def test_a_config_without_corrections_still_needs_evaluations(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, LOOP.split("corrections:")[0]))
    assert any("evaluations: expected this key" in p for p in info.value.problems), info.value.problems


def test_the_shipped_correction_loop() -> None:
    config = load_config(ROOT / "experiments" / "corrections.yaml")
    loop = config.corrections
    assert loop is not None and loop.policy == "all20" and len(loop.rounds) == 4
    faults = load_config(ROOT / "experiments" / "faults.yaml")
    paper = tuple(d for d in faults.demonstrations if not d.faults)  # faults.yaml adds 4 recovery demonstrations
    assert config.demonstrations == paper and len(paper) == 20
    assert dict(config.merged) == {"all20": tuple(d.id for d in paper)} == {"all20": faults.merged["all20"]}
    subjects = [s for ev in loop.rounds for s in ev.subjects or ()]
    assert len(subjects) == len(set(subjects)) == 20
    suction = ({"kind": "suction_loss", "during": "position", "after": 2.0, "seconds": 0.5},)
    assert all(ev.faults == suction for ev in loop.rounds)
    others = [p for p in sorted((ROOT / "experiments").glob("*.yaml")) if p.name != "corrections.yaml"]
    used = [_used(load_config(p)) for p in others]
    mine = _episodes(config)
    assert not mine[0] & set().union(*(u[0] for u in used)), "the rounds' subjects are nobody else's"
    assert not mine[1] & set().union(*(u[1] for u in used)), "the rounds' seeds are nobody else's"
