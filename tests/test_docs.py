"""Every shell and Python block of README.md and docs/*.md runs as written and prints what the docs show.

What runs: fenced blocks tagged ``bash``, ``sh`` or ``console`` (shell, run by ``bash -e -o pipefail``) and
``python`` (run by this interpreter). Blocks tagged otherwise (``yaml``, ``json``, ``text``, none) are not run.

Long blocks: a block whose fence line directly follows a line ``<!-- long -->`` (one that runs an episode, an
experiment, an installation or the test suite) is skipped unless the environment sets ``WRC_DOCS_LONG=1``::

    WRC_DOCS_LONG=1 python -m pytest -q -p no:xdist tests/test_docs.py

A block that installs packages (its text has ``pip install``) never runs, long or not: it would install the temporary
copy into the interpreter running the tests.

Where: the blocks of one document run in the order they appear, in one temporary copy of the repository (its files
without ``.git``, virtual environments and outputs), so a block may read what an earlier block of the same document
wrote (``out/policy.yaml``) and no block writes into the checkout. In that copy ``.venv/bin/wrc``,
``.venv/bin/lint-imports`` and ``.venv/bin/python`` run this interpreter's, and ``wrc`` is on the ``PATH``.

Shown output, checked where a document shows it:

- in a ``console`` block a line ``$ COMMAND`` is a command (a trailing ``\\`` continues it on the next line) and
  the lines up to the next command are what it prints, standard output and standard error together;
- a ``bash``, ``sh`` or ``python`` block directly followed by a ``text`` block (only blank lines between): the
  ``text`` block is what the block prints.

Every command must succeed (exit status 0); a doc that shows a failing command shows its status explicitly
(``$ wrc guards check bad.yaml || echo "exit status $?"``). Shown and printed lines are compared one by one,
trailing spaces ignored. In a shown line ``...`` stands for any text, a line that is only ``...`` for any number of
lines, and a number written ``~12.3`` for any number (a timing figure, which differs from one run to the next).
PyBullet's build banner (``pybullet build time: ...``) is not compared.
The conventions are documented for writers in docs/writing-docs.md.
"""

from __future__ import annotations

import os
import re
import shutil
import stat
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = ["README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md"))]
LONG_MARKER = "<!-- long -->"
INSTALLS = "pip install"
"""A block with this text is never run (module docstring)."""
LONG = os.environ.get("WRC_DOCS_LONG") == "1"
SHELL = {"bash", "sh", "console"}
RUN = SHELL | {"python"}
TOOLS = ("wrc", "lint-imports")   # the commands of .venv/bin the docs call, besides python
TIMEOUT = 300          # seconds a block that is not long may take (a loaded machine runs `wrc learn` in seconds)
NOT_COPIED = {".git", ".venv", "venv", "out", "build", "dist", "__pycache__", ".pytest_cache", ".mypy_cache",
              ".ruff_cache", ".import_linter_cache", ".hypothesis", "node_modules"}

BANNER = "pybullet build time:"
_FENCE = re.compile(r"^(?P<indent> {0,3})```(?P<lang>[\w+-]*)\s*$")    # indented 4 or more: a code block
_CLOSE = re.compile(r"^ {0,3}```\s*$")
_TIMING = re.compile(r"~\d+(?:\.\d+)?")
_NUMBER = r"\d+(?:\.\d+)?"


@dataclass(frozen=True)
class Block:
    """One fenced block of a document: where it is, its tag, its text, whether it is long, what it shows."""

    document: str
    line: int                      # the fence's line, 1-based
    lang: str
    text: str
    long: bool
    shown: str | None              # a following ``text`` block (non-console blocks), else None

    @property
    def id(self) -> str:
        return f"{self.document}:{self.line}"


def parse_blocks(document: str, text: str) -> list[Block]:
    """The fenced blocks of ``text`` in order; a fence indented by up to 3 spaces (in a list item) counts, its indent
    removed from the block's lines (4 spaces make an indented code block, whose text is not a fence)."""
    lines = text.split("\n")
    raw: list[tuple[int, str, str, bool, int]] = []      # line, lang, text, long, the line after the closing fence
    i = 0
    while i < len(lines):
        fence = _FENCE.match(lines[i])
        if fence is None:
            i += 1
            continue
        indent = len(fence.group("indent"))
        end = i + 1
        while end < len(lines) and not _CLOSE.match(lines[end]):
            end += 1
        if end == len(lines):
            raise ValueError(f"{document}:{i + 1}: a fenced block that is never closed")
        body = "\n".join(line[indent:] if line[:indent].strip() == "" else line.lstrip()
                         for line in lines[i + 1:end])
        marked = i > 0 and lines[i - 1].strip() == LONG_MARKER
        raw.append((i + 1, fence.group("lang"), body, marked, end + 1))
        i = end + 1
    blocks: list[Block] = []
    for k, (line, lang, body, marked, after) in enumerate(raw):
        shown = None
        if k + 1 < len(raw) and raw[k + 1][1] == "text" and lang in RUN - {"console"}:
            between = lines[after:raw[k + 1][0] - 1]
            if all(not line_.strip() for line_ in between):
                shown = raw[k + 1][2]
        blocks.append(Block(document, line, lang, body, marked, shown))
    return blocks


def console_commands(text: str) -> list[tuple[str, str | None]]:
    """A console block's commands, each with the output shown after it (None when it shows none)."""
    commands: list[tuple[str, list[str]]] = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("$ "):
            command = line[2:]
            while command.endswith("\\") and i + 1 < len(lines):
                i += 1
                command += "\n" + lines[i]        # bash reads the backslash-newline as one line
            commands.append((command, []))
        elif commands:
            commands[-1][1].append(line)
        elif line.strip():
            raise ValueError(f"console block: text before the first '$ ' command: {line!r}")
        i += 1
    result: list[tuple[str, str | None]] = []
    for command, output in commands:
        shown = "\n".join(output).strip("\n")
        result.append((command, shown or None))
    return result


def _line_pattern(shown: str) -> re.Pattern[str]:
    """A shown line as a pattern: ``...`` any text, ``~N`` any number, the rest literal."""
    parts = []
    for piece in re.split(r"(\.\.\.|~\d+(?:\.\d+)?)", shown):
        if piece == "...":
            parts.append(".*")
        elif _TIMING.fullmatch(piece):
            parts.append(_NUMBER)
        else:
            parts.append(re.escape(piece))
    return re.compile("".join(parts))


def output_matches(shown: str, printed: str) -> bool:
    """Whether ``printed`` is what ``shown`` shows (line by line; ``...`` and ``~N`` as the module docstring says).

    PyBullet's build banner (``pybullet build time: ...``), which the library prints when it loads, is not compared.
    """
    want = [line.rstrip() for line in shown.strip("\n").split("\n")]
    got = [line.rstrip() for line in printed.strip("\n").split("\n")
           if printed.strip() and not line.startswith(BANNER)]

    def match(w: int, g: int) -> bool:
        if w == len(want):
            return g == len(got)
        if want[w] == "...":
            return any(match(w + 1, k) for k in range(g, len(got) + 1))
        return g < len(got) and _line_pattern(want[w]).fullmatch(got[g]) is not None and match(w + 1, g + 1)

    return match(0, 0)


def all_blocks() -> list[Block]:
    blocks: list[Block] = []
    for document in DOCUMENTS:
        blocks += [b for b in parse_blocks(document, (ROOT / document).read_text(encoding="utf-8")) if b.lang in RUN]
    return blocks


BLOCKS = all_blocks()


def _wrapper(path: Path, target: str) -> None:
    path.write_text(f'#!/bin/sh\nexec "{target}" "$@"\n', encoding="utf-8")
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)


def _copy_of_repository(folder: Path) -> Path:
    """A copy of the repository in ``folder`` with a ``.venv/bin`` whose ``wrc`` and ``python`` are this one's."""
    copy = folder / "repo"
    shutil.copytree(ROOT, copy, symlinks=True,
                    ignore=lambda _dir, names: [n for n in names if n in NOT_COPIED or n.endswith(".egg-info")])
    bin_dir = copy / ".venv" / "bin"
    bin_dir.mkdir(parents=True)
    _wrapper(bin_dir / "python", sys.executable)
    for tool in TOOLS:
        found = shutil.which(tool, path=str(Path(sys.executable).parent)) or shutil.which(tool)
        assert found is not None or tool != "wrc", "no wrc on the PATH: install the project (pip install -e .)"
        if found is not None:
            _wrapper(bin_dir / tool, found)
    return copy


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One copy of the repository per document, made when its first block runs."""
    return {}


def _folder(folders: dict[str, Path], document: str, tmp_path_factory: pytest.TempPathFactory) -> Path:
    if document not in folders:
        folders[document] = _copy_of_repository(tmp_path_factory.mktemp(document.replace("/", "_")))
    return folders[document]


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["PYTHONUNBUFFERED"] = "1"      # standard output and standard error in the order they were written
    env["MPLBACKEND"] = "Agg"
    env.pop("DISPLAY", None)
    return env


def _run(argv: list[str], cwd: Path, what: str, long: bool) -> str:
    try:
        done = subprocess.run(argv, cwd=cwd, env=_environment(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, timeout=None if long else TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{what}: still running after {TIMEOUT} s; mark the block {LONG_MARKER}")
    assert done.returncode == 0, f"{what}: exit status {done.returncode}\n{done.stdout}"
    return done.stdout


def _check_shown(what: str, shown: str | None, printed: str) -> None:
    if shown is not None:
        assert output_matches(shown, printed), f"{what}: printed\n{printed}\nbut the doc shows\n{shown}"


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_block_runs_as_written(block: Block, folders: dict[str, Path],
                               tmp_path_factory: pytest.TempPathFactory) -> None:
    if INSTALLS in block.text:
        pytest.skip(f"installs packages ({INSTALLS!r}): never run, it would install the copy into this environment")
    if block.long and not LONG:
        pytest.skip(f"marked {LONG_MARKER}: WRC_DOCS_LONG=1 runs it")
    cwd = _folder(folders, block.document, tmp_path_factory)
    if block.lang == "console":
        for command, shown in console_commands(block.text):
            what = f"{block.id}: $ {command}"
            _check_shown(what, shown, _run(["bash", "-e", "-o", "pipefail", "-c", command], cwd, what, block.long))
    elif block.lang == "python":
        script = cwd / f"block_{block.line}.py"
        script.write_text(block.text + "\n", encoding="utf-8")
        _check_shown(block.id, block.shown, _run([sys.executable, script.name], cwd, block.id, block.long))
    else:
        _check_shown(block.id, block.shown,
                     _run(["bash", "-e", "-o", "pipefail", "-c", block.text], cwd, block.id, block.long))


# ------------------------------------------------------------------------------------------------ the conventions


def test_every_document_has_runnable_blocks_found() -> None:
    """The parser finds blocks in the README, and every block it runs has a tag it knows."""
    assert any(b.document == "README.md" for b in BLOCKS)
    assert {b.lang for b in BLOCKS} <= RUN


@pytest.mark.parametrize(("shown", "printed", "expected"), [
    ("a: 20 states", "a: 20 states", True),
    ("a: 20 states", "a: 21 states", False),
    ("a: 20 states", "a: 20 states\nwrote x", False),               # a line printed but not shown
    ("simulated in ~48.6 s", "simulated in 3.25 s", True),         # a timing figure
    ("simulated in 48.6 s", "simulated in 3.25 s", False),         # a figure not marked as timing
    ("simulated in ~48.6 s", "simulated in fast s", False),
    ("t=   4.000 ... -> grasp", "t=   4.000  static [s3]  dynamic [s3]  -> grasp", True),
    ("first\n...\nlast", "first\nx\ny\nlast", True),
    ("first\n...\nlast", "first\nlast", True),
    ("first\n...\nlast", "first\nx\nlast but not", False),
    ("ok (1+1) [x]", "ok (1+1) [x]   ", True),                      # literal brackets, trailing spaces
    ("ok", "pybullet build time: Jan 29 2025 23:17:20\nok", True),   # PyBullet's banner
    ("ok", "", False),
])
def test_output_matches(shown: str, printed: str, expected: bool) -> None:
    assert output_matches(shown, printed) is expected


def test_parse_blocks_marks_long_and_pairs_shown_text() -> None:
    text = "\n".join([
        "```bash", "wrc inspect x.yaml", "```", "", "```text", "x: 1 model", "```",
        "<!-- long -->", "```console", "$ wrc run \\", "  --quiet", "done", "$ echo hi", "```",
        "- item", "  ```python", "  print(1)", "  ```",
        "", "    ```bash", "    not a fence: an indented code block", "    ```",
    ])
    blocks = parse_blocks("doc.md", text)
    assert [(b.line, b.lang, b.long, b.shown) for b in blocks] == [
        (1, "bash", False, "x: 1 model"), (5, "text", False, None), (9, "console", True, None),
        (16, "python", False, None)]
    assert blocks[3].text == "print(1)"
    assert console_commands(blocks[2].text) == [("wrc run \\\n  --quiet", "done"), ("echo hi", None)]
