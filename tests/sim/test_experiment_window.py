"""``wrc experiment`` on the window task: the config (a task key, one policy per robot, trials), the stage flags of
each episode and Table I beside the paper's in results.md."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main
from sim.experiment.config import ConfigError, load_config
from sim.experiment.results import wilson
from sim.experiment.runner import groups_of

ROOT = Path(__file__).resolve().parents[2]
SMALL = Path(__file__).with_name("drl_table1_small.yaml")

GOOD = """\
name: w
task: window_installation
policies:
  files:
    both: shipped
evaluations:
  - {name: g1, policies: all, trials: 3, seed_start: 0}
  - {name: g2, policies: all, trials: 2, seed_start: 100}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "c.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_table_i_config_is_ten_groups_of_a_hundred_trials() -> None:
    config = load_config(ROOT / "experiments" / "drl_table1.yaml")
    assert config.scene == "window_installation" and len(config.evaluations) == 10
    seeds = [g.seed for ev in config.evaluations for g in groups_of(ev, config.policy_ids(), config)]
    assert len(seeds) == 1000 and len(set(seeds)) == 1000
    assert set(config.files["executives"]) == {"ugv", "arm"}  # type: ignore[arg-type]


def test_trials_expand_to_seeds_from_seed_start_at_the_task_s_tick_rate(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, GOOD))
    groups = [groups_of(ev, config.policy_ids(), config) for ev in config.evaluations]
    assert [[g.seed for g in gs] for gs in groups] == [[0, 1, 2], [100, 101]]
    assert all(ev.tick_hz == 10.0 for ev in config.evaluations)
    assert Path(config.files["both"]["arm"]).name == "arm.yaml"  # type: ignore[index]


@pytest.mark.parametrize("old, new, expected", [
    ("    both: shipped", "    both: {ugv: shipped}", "c.yaml:5: policies.files.both.arm: expected this robot's policy"),
    ("    both: shipped", "    both: {ugv: shipped, arm: shipped, dog: x.yaml}",
     "c.yaml:5: policies.files.both.dog: expected a robot of the task (ugv, arm)"),
    ("trials: 3, seed_start: 0}", "trials: 0, seed_start: 0}", "evaluations.g1.trials: expected an integer in 1..100000"),
    ("trials: 3, seed_start: 0}", "seed_start: 0}", "evaluations.g1.trials: expected trials: N"),
    ("trials: 3, seed_start: 0}", "trials: 3, seed_start: 0, panels: 2}",
     "evaluations.g1.panels: expected no panels (task 'window_installation' takes none)"),
    ("trials: 3, seed_start: 0}", "trials: 3, subjects: 0..2, seed_start: 0}",
     "evaluations.g1.trials: expected either trials or subjects"),
    ("policies:\n", "demonstrations: [{subjects: 0, seeds: [1]}]\npolicies:\n",
     "c.yaml:3: demonstrations: expected no demonstrations (task 'window_installation' records none: it evaluates "
     "given policies"),
])
def test_a_bad_window_config_names_file_line_and_field(tmp_path: Path, old: str, new: str, expected: str) -> None:
    assert old in GOOD
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, GOOD.replace(old, new)))
    assert expected in str(info.value)


def test_a_small_table_i_runs_and_results_md_shows_it_beside_the_paper(tmp_path: Path) -> None:
    folder = tmp_path / "out"
    assert main(["experiment", str(SMALL), "-o", str(folder), "--quiet", "--jobs", "2"]) == 0
    records = [json.loads(line) for line in (folder / "episodes.jsonl").read_text().splitlines()]
    episodes = [r for r in records if r.get("kind") == "episode"]
    assert len(episodes) == 3
    assert all(set(r["stages"]) == {"arrive", "pick", "install"} for r in episodes)
    summary = json.loads((folder / "results.json").read_text())
    table = summary["stage_table"]
    assert [row["trials"] for row in table["rows"]] == [2, 1]
    installed = sum(bool(r["stages"]["install"]) for r in episodes)
    assert table["totals"]["install"] == installed
    lo, hi = wilson(installed, 3)
    assert table["rates"]["install"]["ci95"] == [round(lo, 4), round(hi, 4)]
    text = (folder / "results.md").read_text()
    assert "## Table I: arrivals, pickups and installations (paper | ours)" in text
    assert "| total | 1000 \\| 3 | 975 \\|" in text
    assert "| install given arrive and pick | 84.0% |" in text
