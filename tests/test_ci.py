"""`.ci/run` runs exactly the test command the README gives."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_test_command() -> str:
    """The command of the README's block after "Install and run the tests" (marked long: docs/writing-docs.md)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"Install and run the tests[^\n]*\n+(?:<!-- long -->\n)?```bash\n(.+?)\n```", text, re.DOTALL)
    assert block is not None, "README.md: no test command after 'Install and run the tests'"
    return block.group(1).strip()


def test_ci_runs_the_readme_test_command() -> None:
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    commands = [line for line in script.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    assert commands[-1] == readme_test_command(), script
    assert " -m pytest " in commands[-1]
