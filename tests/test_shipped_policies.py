"""The shipped policies are what `wrc learn` writes from the shipped demonstrations (README.md, "What is where").

Learning is cheap, so every policy is learned again from its shipped recording, in the recording's folder or from
the repository's root as the README's commands do, and compared with the shipped file, leading comment lines aside
(a file may start with an editor's schema comment). Recording a demonstration again takes an episode; with
``WRC_DOCS_LONG=1`` the demonstrations are recorded again too and compared byte for byte.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from executive.cli import main

ROOT = Path(__file__).resolve().parents[1]
LONG = os.environ.get("WRC_DOCS_LONG") == "1"
BOX = "examples/box_handover/box_handover/policy"

# (the folder learning runs in, the recording as given there, the extra arguments, the shipped policy)
POLICIES = [
    (".", "policies/panel_installation/demonstration.jsonl", [], "policies/panel_installation/policy.yaml"),
    (".", "policies/window_installation/demonstration.jsonl", ["--agent", "ugv"],
     "policies/window_installation/ugv.yaml"),
    (".", "policies/window_installation/demonstration.jsonl", ["--agent", "arm"],
     "policies/window_installation/arm.yaml"),
    (BOX, "demonstration.jsonl", [], f"{BOX}/policy.yaml"),
]

# (the arguments of `wrc record` before -o, the shipped recording)
RECORDINGS = [
    (["--subject", "0", "--seed", "1", "--plain"], "policies/panel_installation/demonstration.jsonl"),
    (["--task", "window_installation", "--seed", "1"], "policies/window_installation/demonstration.jsonl"),
    (["--task", "box_handover", "--subject", "0", "--seed", "1"], f"{BOX}/demonstration.jsonl"),
]


def without_leading_comments(text: str) -> str:
    """``text`` from its first line that is neither blank nor a ``#`` comment."""
    lines = text.splitlines(keepends=True)
    while lines and (not lines[0].strip() or lines[0].lstrip().startswith("#")):
        lines.pop(0)
    return "".join(lines)


def test_without_leading_comments() -> None:
    text = "# yaml-language-server: $schema=x.json\n# a header\n\nformat: wrc-policy/1\n# kept\nmodels: []\n"
    assert without_leading_comments(text) == "format: wrc-policy/1\n# kept\nmodels: []\n"


@pytest.mark.parametrize(("folder", "recording", "extra", "shipped"), POLICIES, ids=[p[3] for p in POLICIES])
def test_learning_the_shipped_demonstration_gives_the_shipped_policy(
        folder: str, recording: str, extra: list[str], shipped: str, tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(ROOT / folder)
    learned = tmp_path / "policy.yaml"
    assert main(["learn", recording, *extra, "-o", str(learned)]) == 0, capsys.readouterr()
    want = without_leading_comments((ROOT / shipped).read_text(encoding="utf-8"))
    got = without_leading_comments(learned.read_text(encoding="utf-8"))
    assert got == want, (f"{shipped} is not what `wrc learn {recording} {' '.join(extra)}` writes (in {folder}); "
                         "learn it again (README.md)")


@pytest.mark.skipif(not LONG, reason="records an episode per demonstration: WRC_DOCS_LONG=1 runs it")
@pytest.mark.parametrize(("arguments", "shipped"), RECORDINGS, ids=[r[1] for r in RECORDINGS])
def test_recording_again_gives_the_shipped_demonstration(arguments: list[str], shipped: str, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    recorded = tmp_path / "demonstration.jsonl"
    main(["record", *arguments, "-o", str(recorded)])
    assert recorded.read_bytes() == (ROOT / shipped).read_bytes(), (
        f"{shipped} is not what `wrc record {' '.join(arguments)}` writes; record it again (README.md)")
