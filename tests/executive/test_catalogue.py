"""The skill catalogue the executive is handed: the installed skills as the executive reads them (the entry points)
and as the skills package does (its registry) agree; a given catalogue says what it lacks."""

from __future__ import annotations

import importlib.metadata as metadata
from pathlib import Path

import pytest

from executive.catalogue import InstalledSkills, SkillInfo, StaticCatalogue, UnknownSkillError
from skills.registry import SkillRegistry


def test_the_executive_reads_the_installed_skills_as_the_registry_does() -> None:
    installed, registry = InstalledSkills(), SkillRegistry()
    assert installed.names() == registry.names() == registry.available()
    for name in registry.names():
        cls = registry.get(name)
        assert installed.info(name) == registry.info(name) == SkillInfo(name, cls.moves, frozenset(cls.goal),
                                                                        cls.description, cls.goal)
    assert installed.describe() == registry.describe()
    assert type(installed.make("position", model="mobile_manipulator")) is registry.get("position")


def test_an_entry_point_that_is_no_skill_is_refused(tmp_path: Path) -> None:
    dist = tmp_path / "wrc_not_a_skill-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: wrc-not-a-skill\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[wrc.skills]\nnow = time:time\nmapping = collections:OrderedDict\n")
    installed = InstalledSkills.from_distributions([metadata.PathDistribution(dist)])
    assert installed.names() == ["mapping", "now"]
    with pytest.raises(TypeError, match=r"entry point 'now' = 'time:time' is not a class"):
        installed.info("now")
    with pytest.raises(TypeError, match=r"'mapping' = 'collections:OrderedDict' is not a skill class: it needs "
                                        r"description \(str\), parameters \(a mapping\) and moves"):
        installed.info("mapping")
    with pytest.raises(TypeError, match=r"is not a Skill subclass"):
        SkillRegistry.from_distributions([metadata.PathDistribution(dist)]).get("mapping")


def test_a_given_catalogue_lists_what_it_knows() -> None:
    skills = StaticCatalogue([SkillInfo("wave", frozenset({"arm"}), frozenset({"hand"}), "wave a hand")])
    assert skills.names() == ["wave"] and skills.info("wave").goal_keys == {"hand"}
    with pytest.raises(UnknownSkillError, match=r"^unknown skill 'fly'; known skills: wave$"):
        skills.info("fly")
    with pytest.raises(TypeError, match="makes none"):
        skills.make("wave", model="mobile_manipulator")
    with pytest.raises(UnknownSkillError, match="known skills: none"):
        StaticCatalogue([]).make("wave")


def test_a_skill_moves_only_known_parts() -> None:
    with pytest.raises(ValueError, match=r"skill 'fly' moves \['wings'\]; a skill moves some of \['arm', 'chassis', "
                                         r"'tool'\]"):
        SkillInfo("fly", frozenset({"wings"}), frozenset())
