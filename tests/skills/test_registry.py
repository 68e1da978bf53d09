"""Registry: every registered skill instantiates headless; entry-point plugins are found; unknown names list known."""
from __future__ import annotations

import importlib.metadata as metadata
import sys
import textwrap
from pathlib import Path

import pytest

from executive.catalogue import UnknownSkillError
from skills import registry
from skills.registry import SkillRegistry
from skills.skill import Skill

EXPECTED = {"grasp", "position", "release", "reposition", "attach", "detach", "arm_to_configuration",
            "arm_to_pose", "chassis_to_location", "chassis_to_pose"}


def test_all_registered() -> None:
    assert EXPECTED <= set(registry.available())
    names = [n for n, _ in registry.describe()]
    assert names == sorted(names)
    assert all(desc for _, desc in registry.describe())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_skill_instantiates_headless(name: str) -> None:
    skill = registry.make(name, model="mobile_manipulator")
    assert isinstance(skill, Skill) and skill.name == name
    assert skill.robot is None and skill.status is None


def test_unknown_skill_lists_known() -> None:
    with pytest.raises(UnknownSkillError, match=r"unknown skill 'fly'; known skills: arm_to_configuration, arm_to_pose"):
        registry.make("fly")


def test_unknown_parameter() -> None:
    with pytest.raises(TypeError, match=r"unknown parameter\(s\) \['speed'\]"):
        registry.make("grasp", speed=3)


def _plugin(tmp_path: Path) -> Path:
    (tmp_path / "wrc_test_plugin.py").write_text(textwrap.dedent('''
        from skills.primitives import Attach

        class Wave(Attach):
            name = "wave"
            description = "a test plugin skill"
    '''))
    dist = tmp_path / "wrc_test_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: wrc-test-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[wrc.skills]\nwave = wrc_test_plugin:Wave\n")
    return dist


def test_plugin_from_entry_point_is_found(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _plugin(tmp_path)
    assert "wave" not in registry.available()
    monkeypatch.syspath_prepend(str(tmp_path))
    assert "wave" in registry.available()  # the registry is re-read
    assert ("wave", "a test plugin skill") in registry.describe()
    assert registry.make("wave").name == "wave"
    sys.modules.pop("wrc_test_plugin", None)


def test_registry_from_given_distributions(tmp_path: Path) -> None:
    dist = metadata.PathDistribution(_plugin(tmp_path))
    reg = SkillRegistry.from_distributions([dist])
    assert reg.available() == ["wave"]
    with pytest.raises(UnknownSkillError, match="known skills: wave"):
        reg.get("grasp")
