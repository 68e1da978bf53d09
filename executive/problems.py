"""What is wrong with a file a person wrote, reported the one way the project knows: ``FILE:LINE:COL: FIELD: ...``.

A :class:`Problem` is one thing wrong: the file, the line and column (from 1; left out when not known, or when the
problem is the whole file's), the field and the message. Its text is ``FILE:LINE:COL: FIELD: MESSAGE``, the parts
not known left out (``FILE:LINE: FIELD: MESSAGE`` for a loader that knows lines only, ``FILE: MESSAGE`` for a file
that cannot be read).

A loader reads its file (:func:`read_text` bounds its size and checks UTF-8; YAML goes through
:mod:`executive.yamlfile`), checks the *whole* file, adds one :class:`Problem` per problem to a :class:`Problems`
collector, and at the end raises its error class — a :class:`FileProblems` — listing every problem::

    problems = Problems(path)
    problems.add(line, "format", '"wrc-demo/1"', found)      # FILE:LINE: format: expected "wrc-demo/1", found ...
    problems.note(line, "steps[1]: unknown step 'dance'")   # FILE:LINE: steps[1]: unknown step 'dance'
    problems.raise_if_any(RecordingError)

Every loader's error is a :class:`FileProblems` (a subclass names the kind a caller catches: ``PolicyError``,
``GuardError``, ``ConfigError``, ...). Values shown in a message go through :func:`brief`, which renders at most a
few hundred characters however big (or deep) the value is, and text through :func:`shorten`: a message never embeds
a huge value.
"""

from __future__ import annotations

import difflib
import json
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

MAX_SHOWN = 50
"""Problems written into an error's message (all of them stay in ``problems``)."""
SHOWN_CHARS = 200
"""About how many characters of a value a message shows."""
ELLIPSIS = "..."
"""What ends a text that :func:`shorten` cut."""


class Problem(str):
    """One thing wrong with a file, as the text a person reads (``FILE:LINE:COL: FIELD: MESSAGE``) that also keeps
    its parts: ``path`` (``""`` for a name that is not a file, such as an unknown task's), ``line`` and ``col``
    (from 1; ``None`` when not known), ``field`` (``""`` when none) and ``message``. It compares, sorts and prints
    as its text."""

    path: str
    line: int | None
    col: int | None
    field: str
    message: str

    def __new__(cls, path: str | os.PathLike[str], line: int | None, col: int | None, field: str,
                message: str) -> Problem:
        path = str(path)
        where = path + (f":{line}" if line is not None else "") + (f":{col}" if line is not None and
                                                                    col is not None else "")
        said = f"{field}: {message}" if field else message
        self = super().__new__(cls, f"{where}: {said}" if where else said)
        self.path, self.line, self.col, self.field, self.message = path, line, col, field, message
        return self

    def __getnewargs__(self) -> tuple[Any, ...]:  # type: ignore[override]
        return (self.path, self.line, self.col, self.field, self.message)

    @property
    def text(self) -> str:
        """What is wrong, without the place: ``FIELD: MESSAGE`` (or ``MESSAGE``)."""
        return f"{self.field}: {self.message}" if self.field else self.message

    def order(self) -> tuple[int, int]:
        """Where the problem is in its file, to sort by (the whole file's problems first)."""
        return (self.line or 0, self.col or 0)


def in_file_order(problems: Iterable[Problem]) -> list[Problem]:
    """``problems`` sorted by line and column (a stable sort: problems at one place keep their order)."""
    return sorted(problems, key=Problem.order)


class FileProblems(ValueError):
    """A file that cannot be used; ``problems`` holds one :class:`Problem` per problem.

    The message says each problem once, with its place: a single problem is the message (``FILE:LINE: key 'x' must
    be a number, got 'three'``); several are ``FILE: N problem(s) in WHAT:`` and the problems, one a line.
    """

    what = "file"

    def __init__(self, path: str | os.PathLike[str], problems: Iterable[Problem]) -> None:
        self.path = str(path)
        self.problems: list[Problem] = list(problems)
        super().__init__(self._message())

    def _message(self) -> str:
        n = len(self.problems)
        if n == 0:
            return f"{self.path}: unusable {self.what}"
        if n == 1:
            return str(self.problems[0])
        listed = self.problems[:MAX_SHOWN]
        more = [f"... and {n - MAX_SHOWN} more"] if n > MAX_SHOWN else []
        return "\n".join([f"{self.path}: {n} problem(s) in {self.what}:", *listed, *more])


SUGGEST_AMONG = 1000
"""Close names are looked for among at most this many known names (difflib is slow on more)."""


CLOSE = 0.7
"""How alike (difflib's ratio) a name must be to a known one to be suggested: ``timout`` -> ``timeout`` (0.92),
``tsk`` -> ``task`` (0.86), not ``dance`` -> ``place`` (0.6)."""


def close_names(name: Any, known: Iterable[Any], *, cutoff: float = CLOSE) -> list[str]:
    """The names of ``known`` close to ``name`` (:mod:`difflib`, at most three, the closest first); none when
    ``name`` is not a string or there are more than :data:`SUGGEST_AMONG` names."""
    names = sorted({str(k) for k in known})
    if not isinstance(name, str) or len(names) > SUGGEST_AMONG:
        return []
    return difflib.get_close_matches(name, names, n=3, cutoff=cutoff)


def did_you_mean(name: Any, known: Iterable[Any], *, cutoff: float = CLOSE) -> str:
    """`` (did you mean 'a' or 'b'?)`` for the :func:`close_names` of ``name``; empty when there are none."""
    close = close_names(name, known, cutoff=cutoff)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


def unknown_key(key: Any, known: Iterable[Any], where: str = "", *, given: Iterable[Any] = ()) -> str:
    """The one message of a key a file of a person's may not have: ``unknown key 'timout' (did you mean
    'timeout'?); expected one of name, timeout, ...`` (the close names, when there are any); ``where`` (``in guard
    'g'``) follows the key. Every loader of a file people write says it so (task files, strategies, experiment
    configs, guards, policies, robot descriptions, perception settings). The keys ``given`` beside it are not
    suggested (the mapping has them already)."""
    known = list(known)
    taken = set(given)
    shown = quoted(key, 80) if isinstance(key, str) else brief(key, 80)
    return (f"unknown key {shown}" + (f" {where}" if where else "")
            + did_you_mean(key, [k for k in known if k not in taken])
            + f"; expected one of {', '.join(str(k) for k in known) or 'none'}")


class UnreadableFile(ValueError):
    """A file that cannot be read as text: missing, too big, or not UTF-8. ``problem`` names the file (and, for
    undecodable bytes, the line, the column and the byte offset)."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        super().__init__(str(problem))


def read_text(path: str | os.PathLike[str], *, max_bytes: int) -> str:
    """The UTF-8 text of a file of at most ``max_bytes`` bytes; raises :class:`UnreadableFile` otherwise."""
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except (OSError, ValueError) as err:  # ValueError: a NUL in the path
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise UnreadableFile(Problem(path, None, None, "", f"cannot read: {reason}")) from err
    if len(data) > max_bytes:
        raise UnreadableFile(Problem(path, None, None, "", f"cannot read: larger than {max_bytes} bytes; "
                                     "expected a file of at most that size"))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise UnreadableFile(Problem(path, line, col, "", f"not UTF-8 text: byte 0x{data[err.start]:02x} at byte "
                                     f"offset {err.start} ({err.reason}); expected UTF-8 text")) from err


def is_file(path: str | os.PathLike[str]) -> bool:
    """``Path(path).is_file()`` that is False (not an exception) for names the system refuses (too long, ...)."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


class TooManyProblems(Exception):
    """Raised by a :class:`Problems` collector given a ``limit`` when it holds that many problems (the last one says
    that the reader stopped); the reader catches it and raises its error with what it found."""


class Problems:
    """Collects the problems of one file, one :class:`Problem` each, in ``items``.

    Args:
        path: The file, as it is to be named in every message.
        quote_strings: Show string values as JSON (``found "ghost"``, the recordings' form) or as they are
            (``found ghost``, the policy's form).
        limit: Stop at this many problems: the next one added raises :class:`TooManyProblems` after a last
            problem ``stopped after N problems`` (no limit: ``None``).
    """

    def __init__(self, path: str | os.PathLike[str], *, quote_strings: bool = True, limit: int | None = None) -> None:
        self.path = str(path)
        self.items: list[Problem] = []
        self._quote_strings = quote_strings
        self._limit = limit

    def __len__(self) -> int:
        return len(self.items)

    def add(self, line: int | None, fieldname: str, expected: str, found: Any, *, col: int | None = None) -> None:
        """``FILE:LINE: field: expected ..., found ...``."""
        self.problem(line, col, fieldname, f"expected {expected}, found {self.show(found)}")

    def note(self, line: int | None, text: str, *, col: int | None = None) -> None:
        """``FILE:LINE: text`` (``FILE: text`` without a line)."""
        self.problem(line, col, "", text)

    def problem(self, line: int | None, col: int | None, fieldname: str, message: str) -> None:
        """``FILE:LINE:COL: field: message`` (the parts that are ``None`` or empty left out)."""
        self.items.append(Problem(self.path, line, col, fieldname, message))
        if self._limit is not None and len(self.items) >= self._limit:
            self.items.append(Problem(self.path, line, col, "", f"stopped after {self._limit} problems"))
            raise TooManyProblems

    def show(self, value: Any) -> str:
        """A value as a message shows it (shortened)."""
        if isinstance(value, str):
            if not self._quote_strings:
                return shorten(value, SHOWN_CHARS)
            return json.dumps(shorten(value, 80))
        return brief(value)

    def raise_if_any(self, error: type[FileProblems], *, in_line_order: bool = False) -> None:
        """Raise ``error`` listing every problem, if there are any: in the order found, or in the file's order."""
        if not self.items:
            return
        raise error(self.path, in_file_order(self.items) if in_line_order else self.items)


# --------------------------------------------------------------------------------------------------- brief


def shorten(text: str, limit: int, ellipsis: str = ELLIPSIS) -> str:
    """``text`` if it has at most ``limit`` characters, else its start and ``ellipsis``, ``limit`` characters in
    all. The one way the project cuts a text to a length (a message, a label in a picture); :func:`short`,
    :func:`quoted`, :func:`brief_repr` and :func:`brief` show values through it."""
    return text if len(text) <= limit else text[:max(limit - len(ellipsis), 0)] + ellipsis


def quoted(text: str, limit: int) -> str:
    """``repr(text)``, of at most the first ``limit`` characters of ``text`` and :data:`ELLIPSIS` after the
    closing quote when it had more (``'m^99999'...``): a name a person wrote, quoted in a message."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + ELLIPSIS


def short(text: Any, limit: int = 80) -> str:
    """``str(text)`` cut to ``limit`` characters with ``...`` (a key or name quoted in a field name)."""
    return shorten(text if isinstance(text, str) else brief(text, limit), limit)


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
    return shorten(shown, limit)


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
            return shorten("".join(out), limit)
    return "".join(out)
