"""The import layers (``[tool.importlinter]`` in pyproject.toml, docs/architecture.md), checked by import-linter.

The first test runs ``lint-imports`` on the project: every contract must be kept. The others run it on a scratch
copy of the packages with one forbidden import added, and check that the contract it breaks says so (a contract
that would pass on anything is no contract); :func:`test_every_contract_can_break` checks every contract is among
them.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")
PACKAGES = ("executive", "skills", "sim", "robot_models")
"""The ``root_packages`` of the import-linter configuration."""


def contract_names() -> list[str]:
    """The contracts' names, in the order of pyproject.toml."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    config = text[text.index("[tool.importlinter]"):]
    return re.findall(r'^name = "(.+)"$', config, re.MULTILINE)


def lint_imports(cwd: Path) -> subprocess.CompletedProcess[str]:
    """``lint-imports`` on the packages under ``cwd``, configured by ``cwd/pyproject.toml``."""
    env = {**os.environ, "PYTHONPATH": str(cwd)}
    return subprocess.run([str(LINT_IMPORTS), "--no-cache", "--no-logo"], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120, check=False)


def test_every_contract_is_kept() -> None:
    names = contract_names()
    assert len(names) == 6, names
    result = lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    for name in names:
        assert f"{name} KEPT" in result.stdout, result.stdout
    assert f"Contracts: {len(names)} kept, 0 broken." in result.stdout, result.stdout


def _not_python(folder: str, names: list[str]) -> list[str]:
    """What ``shutil.copytree`` leaves out: caches and every file that is not Python source."""
    return [n for n in names if n == "__pycache__" or not (n.endswith(".py") or (Path(folder) / n).is_dir())]


def scratch_copy(into: Path) -> Path:
    """The packages' Python files and pyproject.toml, copied under ``into``."""
    for package in PACKAGES:
        shutil.copytree(ROOT / package, into / package, ignore=_not_python)
    shutil.copy(ROOT / "pyproject.toml", into / "pyproject.toml")
    return into


def test_the_scratch_copy_keeps_every_contract(tmp_path: Path) -> None:
    """What the tests below break starts from a copy that keeps every contract."""
    result = lint_imports(scratch_copy(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr


PACKAGES_CONTRACT = "between packages, imports only point down: sim, skills, robot_models, executive"
SIM_TASKS_CONTRACT = "sim: the core imports no task, and the tasks not each other"

# (file, line added to it, the contract that must break, the import chain it must name)
VIOLATIONS = [
    ("executive/compiler.py", "import skills.registry", PACKAGES_CONTRACT, "executive.compiler -> skills.registry"),
    ("executive/learning.py", "import robot_models.model", PACKAGES_CONTRACT,
     "executive.learning -> robot_models.model"),
    ("robot_models/model.py", "import skills.skill", PACKAGES_CONTRACT, "robot_models.model -> skills.skill"),
    ("skills/registry.py", "import sim.panel_installation.run", PACKAGES_CONTRACT,
     "skills.registry -> sim.panel_installation.run"),
    ("executive/matching.py", "import sim", "executive and skills never import the simulator or PyBullet",
     "executive.matching -> sim"),
    ("skills/registry.py", "import pybullet", "executive and skills never import the simulator or PyBullet",
     "skills.registry -> pybullet"),
    ("executive/guards/check.py", "import executive.policy",
     "the guard language imports neither the compiler nor the policy file",
     "executive.guards.check -> executive.policy"),
    ("executive/policy.py", "import executive.compiler", "executive: layers only point down",
     "executive.policy -> executive.compiler"),
    ("executive/policy.py", "import executive.compiler", "no import cycles inside executive", ".policy -> .compiler"),
    ("executive/runlog.py", "import executive.runtime", "executive: layers only point down",
     "executive.runlog -> executive.runtime"),
    ("executive/matching.py", "import executive.decision", "executive: layers only point down",
     "executive.matching -> executive.decision"),
    ("executive/unplaced.py", "x = 1", "executive: layers only point down", "- executive.unplaced"),
    ("sim/referee.py", "import sim.panel_installation.task", SIM_TASKS_CONTRACT,
     "sim.referee -> sim.panel_installation.task"),
    ("sim/experiment/config.py", "import sim.window_installation.task", SIM_TASKS_CONTRACT,
     "sim.experiment.config -> sim.window_installation.task"),
    ("sim/window_installation/world.py", "import sim.panel_installation.scene", SIM_TASKS_CONTRACT,
     "sim.window_installation.world -> sim.panel_installation.scene"),
    ("sim/panel_installation/episode.py", "import sim.window_installation.robots", SIM_TASKS_CONTRACT,
     "sim.panel_installation.episode -> sim.window_installation.robots"),
    ("sim/unplaced.py", "x = 1", SIM_TASKS_CONTRACT, "- sim.unplaced"),
]


@pytest.mark.parametrize(("path", "line", "contract", "chain"), VIOLATIONS,
                         ids=[f"{v[0]}: {v[1]}" for v in VIOLATIONS])
def test_a_forbidden_import_breaks_its_contract(tmp_path: Path, path: str, line: str, contract: str,
                                                chain: str) -> None:
    copy = scratch_copy(tmp_path)
    target = copy / path
    text = target.read_text(encoding="utf-8") if target.exists() else ""
    target.write_text(f"{text}\n{line}  # added by tests/test_layers.py\n", encoding="utf-8")
    result = lint_imports(copy)
    assert result.returncode == 1, result.stdout + result.stderr
    assert f"{contract} BROKEN" in result.stdout, result.stdout
    assert chain in result.stdout.split("Broken contracts", 1)[1], result.stdout


def test_every_contract_can_break() -> None:
    assert {v[2] for v in VIOLATIONS} == set(contract_names())
