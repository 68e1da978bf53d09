"""bench/bench_experiment.py: the slice of a config it runs (its first N subjects per set) is the config's own, and
loads as an experiment config."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import ModuleType

import pytest
import yaml

from sim.experiment.config import load_config
from tests.bench_script import load

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    return load("bench_experiment")


@pytest.mark.parametrize(("value", "n", "expected"), [("1000..1999", 20, "1000..1019"), ("0..9", 20, "0..9"),
                                                      ([3, 5, 8, 13], 2, [3, 5]), (7, 3, 7)])
def test_the_first_n_subjects_of_a_set(bench: ModuleType, value: object, n: int, expected: object) -> None:
    assert bench._first(value, n) == expected


@pytest.mark.parametrize("name", ["scale", "merged"])
def test_a_slice_sits_beside_its_config_and_loads(bench: ModuleType, name: str, tmp_path: Path) -> None:
    shutil.copytree(ROOT / "experiments", tmp_path / "experiments")  # not beside the shipped file: tests glob it
    config = tmp_path / "experiments" / f"{name}.yaml"
    piece = bench.sliced(config, 2)
    try:
        assert piece.parent == config.parent and piece.read_text().startswith("# yaml-language-server")
        data = yaml.safe_load(piece.read_text())
        original = yaml.safe_load(config.read_text())
        assert data["name"] == f"{original['name']}-first2"
        assert [e["name"] for e in data["evaluations"]] == [e["name"] for e in original["evaluations"]]
        for entry in data["evaluations"] + (data.get("demonstrations") or []):
            lo, _, hi = str(entry["subjects"]).partition("..")
            assert int(hi) - int(lo) == 1
        load_config(piece)  # an experiment config like its original
    finally:
        piece.unlink()
    assert not piece.exists()
