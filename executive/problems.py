"""What is wrong with a file a person wrote, reported the one way the project knows: ``FILE:LINE: ...``.

A loader reads its file with :func:`read_text` (bounded size, UTF-8 checked), checks the *whole* file, adds one line
per problem to a :class:`Problems` collector, and at the end raises its error class — a :class:`FileProblems` —
listing every problem::

    problems = Problems(path)
    problems.add(line, "format", '"wrc-demo/1"', found)      # FILE:LINE: format: expected "wrc-demo/1", found ...
    problems.note(line, "steps[1]: unknown step 'dance'")   # FILE:LINE: steps[1]: unknown step 'dance'
    problems.raise_if_any(RecordingError)

Values shown in a message go through :func:`brief`, which renders at most a few hundred characters however big
(or deep) the value is: a message never embeds a huge value.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

MAX_SHOWN = 50
"""Problems written into an error's message (all of them stay in ``problems``)."""
SHOWN_CHARS = 200
"""About how many characters of a value a message shows."""


class FileProblems(ValueError):
    """A file that cannot be used; ``problems`` holds one ``FILE:LINE: ...`` line per problem.

    The message is ``FILE: N problem(s) in WHAT:`` and the problems, one a line. A subclass that sets
    ``lead_with_first`` starts instead with the first problem, said without its line (``FILE: key 'x' must be a
    number, got 'three'``), then lists every problem with its line: the form of the loaders that used to stop at
    the first problem.
    """

    what = "file"
    lead_with_first = False

    def __init__(self, path: str | os.PathLike[str], problems: list[str]) -> None:
        self.path = str(path)
        self.problems = list(problems)
        super().__init__(self._message())

    def _message(self) -> str:
        n = len(self.problems)
        listed = self.problems[:MAX_SHOWN]
        more = [f"... and {n - MAX_SHOWN} more"] if n > MAX_SHOWN else []
        if not self.lead_with_first:
            return "\n".join([f"{self.path}: {n} problem(s) in {self.what}:", *listed, *more])
        first = self.problems[0] if self.problems else f"{self.path}: unusable {self.what}"
        located = re.match(re.escape(self.path) + r":\d+: ", first)
        head = f"{self.path}: {first[located.end():]}" if located else first
        if n > 1:
            head += f" (and {n - 1} more problem(s) in the {self.what})"
        return "\n".join([head, *listed, *more]) if located or n > 1 else head


class UnreadableFile(ValueError):
    """A file that cannot be read as text: missing, too big, or not UTF-8. The message names the file (and, for
    undecodable bytes, the line and the byte offset)."""


def read_text(path: str | os.PathLike[str], *, max_bytes: int) -> str:
    """The UTF-8 text of a file of at most ``max_bytes`` bytes; raises :class:`UnreadableFile` otherwise."""
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as err:
        raise UnreadableFile(f"{path}: cannot read: {err.strerror or err}") from err
    if len(data) > max_bytes:
        raise UnreadableFile(f"{path}: cannot read: larger than {max_bytes} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise UnreadableFile(f"{path}:{line}: not UTF-8 text: byte 0x{data[err.start]:02x} at byte offset "
                             f"{err.start} ({err.reason})") from err


def is_file(path: str | os.PathLike[str]) -> bool:
    """``Path(path).is_file()`` that is False (not an exception) for names the system refuses (too long, ...)."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


class Problems:
    """Collects the problems of one file, one ``FILE:LINE: ...`` string each, in ``items``.

    Args:
        path: The file, as it is to be named in every message.
        quote_strings: Show string values as JSON (``found "ghost"``, the recordings' form) or as they are
            (``found ghost``, the policy's form).
    """

    def __init__(self, path: str | os.PathLike[str], *, quote_strings: bool = True) -> None:
        self.path = str(path)
        self.items: list[str] = []
        self._quote_strings = quote_strings

    def __len__(self) -> int:
        return len(self.items)

    def add(self, line: int, fieldname: str, expected: str, found: Any) -> None:
        """``FILE:LINE: field: expected ..., found ...``."""
        self.note(line, f"{fieldname}: expected {expected}, found {self.show(found)}")

    def note(self, line: int | None, text: str) -> None:
        """``FILE:LINE: text`` (``FILE: text`` without a line)."""
        self.items.append(f"{self.path}:{line}: {text}" if line is not None else f"{self.path}: {text}")

    def show(self, value: Any) -> str:
        """A value as a message shows it (shortened)."""
        if isinstance(value, str):
            if not self._quote_strings:
                return value if len(value) <= SHOWN_CHARS else value[:SHOWN_CHARS - 3] + "..."
            return json.dumps(value) if len(value) < 80 else json.dumps(value[:77] + "...")
        return brief(value)

    def raise_if_any(self, error: type[FileProblems], *, in_line_order: bool = False) -> None:
        """Raise ``error`` listing every problem, if there are any: in the order found, or in the file's order."""
        if not self.items:
            return
        raise error(self.path, sorted(self.items, key=self._line) if in_line_order else self.items)

    def _line(self, item: str) -> int:
        located = re.match(re.escape(self.path) + r":(\d+): ", item)
        return int(located.group(1)) if located else 0


# --------------------------------------------------------------------------------------------------- brief


def short(text: Any, limit: int = 80) -> str:
    """``str(text)`` cut to ``limit`` characters with ``...`` (a key or name quoted in a field name)."""
    shown = text if isinstance(text, str) else brief(text, limit)
    return shown if len(shown) <= limit else shown[:limit - 3] + "..."


def brief_repr(value: Any, limit: int = SHOWN_CHARS) -> str:
    """``repr(value)`` for a string, number, boolean or None, :func:`brief` for anything else; cut to ``limit``."""
    if isinstance(value, str):
        shown = repr(value[:limit])
    elif isinstance(value, int):
        shown = _integer(value)
    elif value is None or isinstance(value, float):
        shown = repr(value)
    else:
        return brief(value, limit)
    return shown if len(shown) <= limit else shown[:limit - 3] + "..."


class _Token(str):
    """Literal text in the stream :func:`_pieces` yields (as opposed to a value still to render)."""


_END = object()


def _integer(value: int) -> str:
    if abs(value) < 10**30:
        return str(value)
    return f"<an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits>"


def _scalar(value: Any, limit: int) -> str:
    if value is None or isinstance(value, bool):
        return json.dumps(value)
    if isinstance(value, int):
        return _integer(value)
    if isinstance(value, float):
        return json.dumps(value)
    text = value if isinstance(value, str) else str(value)
    return json.dumps(text[:limit + 1])


def _key(key: Any, limit: int) -> str:
    if isinstance(key, str):
        return json.dumps(key[:limit + 1])
    if key is None or isinstance(key, (bool, float)):
        return json.dumps(json.dumps(key))
    if isinstance(key, int):
        return json.dumps(_integer(key))
    return json.dumps(str(key)[:limit + 1])


def _mapping_pieces(value: Mapping[Any, Any], limit: int) -> Iterator[Any]:
    for i, (key, item) in enumerate(value.items()):
        yield _Token((", " if i else "") + _key(key, limit) + ": ")
        yield item
    yield _Token("}")


def _list_pieces(value: list[Any] | tuple[Any, ...], limit: int) -> Iterator[Any]:
    for i, item in enumerate(value):
        if i:
            yield _Token(", ")
        yield item
    yield _Token("]")


def _pieces(value: Any, limit: int) -> Iterator[str]:
    """The text of ``value`` as ``json.dumps`` writes it, piece by piece, with an explicit stack (any depth)."""
    stack: list[Iterator[Any]] = [iter([value])]
    while stack:
        item = next(stack[-1], _END)
        if item is _END:
            stack.pop()
        elif isinstance(item, _Token):
            yield item
        elif isinstance(item, Mapping):
            yield "{"
            stack.append(_mapping_pieces(item, limit))
        elif isinstance(item, (list, tuple)):
            yield "["
            stack.append(_list_pieces(item, limit))
        else:
            yield _scalar(item, limit)


def brief(value: Any, limit: int = SHOWN_CHARS) -> str:
    """``value`` as JSON (``json.dumps``'s text for anything short), cut to ``limit`` characters with ``...``.
    Walks only as much of the value as it shows, so a huge or deeply nested value costs nothing."""
    out: list[str] = []
    size = 0
    for piece in _pieces(value, limit):
        out.append(piece)
        size += len(piece)
        if size > limit:
            return "".join(out)[:limit - 3] + "..."
    return "".join(out)
