"""How every ``wrc`` command writes a file: checked before anything runs, written beside its target, moved into place
only when the command got to the end of it.

The rule (docs/cli.md, "Writing outputs"):

- **Checked first.** :func:`check_output` (also the argparse ``type`` :func:`output_type`) runs while the options
  are read, before any output is opened: the target may not be a folder, its extension must be one the command
  writes, and its folder must exist, or be one :func:`check_output` may create (:data:`CREATE_RULE`).
- **Written beside, moved into place.** :func:`writing` yields a temporary path in the target's folder (same
  extension, so a renderer that picks the format by extension picks the right one); when the block ends without an
  error the file replaces the target at once (``os.replace``); when it raises, the temporary file is removed, the
  folders it created too, and an existing target is left as it was. An interrupted block (Ctrl-C) keeps a streamed
  output (a run log or a recording, ``streamed=True``: every record is whole, its readers take a truncated end) and
  drops any other.

A rejected command therefore never replaces nor truncates an earlier result.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from executive.commands import UsageError

__all__ = ["CREATE_RULE", "check_output", "creatable", "output_type", "write_text", "writing"]

CREATE_RULE = "wrc creates a missing folder only inside the working directory (a relative path without '..')"
"""When :func:`check_output` lets a missing parent folder be created."""


def creatable(folder: Path) -> bool:
    """Whether ``folder`` (missing) may be created: a relative path that stays inside the working directory."""
    return not folder.is_absolute() and ".." not in folder.parts


def check_output(path: str | os.PathLike[str], option: str = "-o",
                 suffixes: Sequence[str] | None = None) -> Path:
    """``path`` as a file the command may write, or :class:`UsageError` naming ``option`` and what is wrong: a
    folder; an extension not among ``suffixes`` (``.png``, ...; None: any); a missing folder outside the working
    directory (:data:`CREATE_RULE`), or a parent that is a file."""
    target = Path(path)
    if str(path) == "" or target.name in ("", ".", ".."):
        raise UsageError(f"{option} {str(path)!r}: expected a file name")
    if target.is_dir():
        raise UsageError(f"{option} {target}: is a folder; expected a file to write (e.g. {target / 'NAME'})")
    if suffixes is not None and target.suffix.lower() not in suffixes:
        raise UsageError(f"{option} {target}: writes {' or '.join(suffixes)} files only, not "
                         f"{target.suffix or 'a file without an extension'}")
    parent = target.parent
    for folder in (parent, *parent.parents):
        if folder.exists():
            if not folder.is_dir():
                raise UsageError(f"{option} {target}: {folder} is a file, not a folder")
            break
    if not parent.is_dir() and not creatable(parent):
        raise UsageError(f"{option} {target}: no folder {parent}; {CREATE_RULE}")
    return target


def output_type(option: str, suffixes: Sequence[str] | None = None) -> Callable[[str], str]:
    """An argparse ``type`` checking an output path with :func:`check_output` (its error: ``argument OPTION: ...``)."""
    import argparse  # noqa: PLC0415 - only the parser needs it

    def check(text: str) -> str:
        try:
            check_output(text, option, suffixes)
        except UsageError as err:
            raise argparse.ArgumentTypeError(str(err).removeprefix(f"{option} ")) from None
        return text

    check.__name__ = "output file"
    return check


def _missing_folders(folder: Path) -> list[Path]:
    """The folders of ``folder`` that do not exist, outermost first."""
    missing = [f for f in (folder, *folder.parents) if not f.exists()]
    return list(reversed(missing))


@contextmanager
def writing(target: str | os.PathLike[str], *, streamed: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``target`` to write to; on a normal end it replaces ``target``.

    An error in the block removes the temporary file and the folders made for it, leaving ``target`` as it was; an
    interrupt (``KeyboardInterrupt``) does the same unless ``streamed`` (a run log, a recording: what was written up
    to the interrupt is kept as the target). Missing folders are made as :data:`CREATE_RULE` allows (the target was
    checked with :func:`check_output`)."""
    final = Path(target)
    made = _missing_folders(final.parent)
    final.parent.mkdir(parents=True, exist_ok=True)
    temporary = final.with_name(f".{final.stem}.{os.getpid()}.partial{final.suffix}")
    try:
        yield temporary
    except KeyboardInterrupt:
        if streamed and temporary.exists():
            os.replace(temporary, final)
        else:
            _discard(temporary, made)
        raise
    except BaseException:
        _discard(temporary, made)
        raise
    if temporary.exists():
        os.replace(temporary, final)
    else:
        _discard(temporary, made)


def _discard(temporary: Path, made: list[Path]) -> None:
    temporary.unlink(missing_ok=True)
    for folder in reversed(made):
        try:
            folder.rmdir()
        except OSError:
            break


def write_text(target: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``target`` through :func:`writing`; returns the target."""
    with writing(target) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(target)
