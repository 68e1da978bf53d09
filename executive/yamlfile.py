"""The project's one YAML reader: safe, bounded, and remembering positions so every error can name its place.

:func:`load_yaml` reads any bytes into plain data (mappings, sequences, strings, numbers, booleans, null) or raises
:class:`YamlFileError` naming ``FILE:LINE:COL`` (and the byte offset for bytes that are not UTF-8).
:func:`compose_yaml` gives the node graph of a text instead, for a reader that needs the exact place of every
scalar (the guard files' expressions); it applies the same limits. Every YAML file of the project, whatever it
holds, is read within the one set of limits :data:`LIMITS` (a :class:`YamlLimits`), so nothing a file says can run
code, hang the reader or blow up memory:

- the file is at most ``LIMITS.max_bytes`` long (a text at most as many characters);
- mappings and sequences nest at most ``LIMITS.max_depth`` deep (counting what aliases stand for);
- aliases (``*name``) may stand for at most ``LIMITS.max_alias_expansion`` values and characters in all (a
  "billion laughs" file of 500 bytes fails at once, before anything is built) and may not refer to the node that
  contains them;
- integers are below ``2**63`` in magnitude, numbers are at most ``LIMITS.max_number_chars`` characters;
- only the plain tags (``!!str``, ``!!int``, ``!!float``, ``!!bool``, ``!!null``, ``!!seq``, ``!!map``) are read;
  a bad value for one of them (``!!int x``, ``!!bool maybe``) or any other tag is an error at its line. Dates are
  read as strings;
- duplicate keys and keys that are not scalars are errors.

Mappings load as :class:`LineDict` and sequences as :class:`LineList` (``dict`` and ``list`` that know their
lines); :func:`line_of` finds the line of a key or an item; :func:`load_mapping` reads a file whose top level must be a
mapping, raising the loader's own error; :func:`unknown_keys` notes the keys of a mapping a loader does not take, each
at its line with the close known names.

A text parsed once is remembered (:data:`PARSED_TEXTS` of them, each at most :data:`MAX_REMEMBERED_BYTES`): parsing
it again hands out a fresh copy of what was read, so an experiment's worker that loads the same robot models,
policies and guards for every episode parses each once (the pure-Python reader is ~15x slower than the copy).
"""

from __future__ import annotations

import copy
import os
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from executive.problems import FileProblems, Problem, Problems, UnreadableFile, brief, read_text, shorten, unknown_key


@dataclass(frozen=True)
class YamlLimits:
    """What the YAML reader accepts of a file: one set for every file of the project (policies, guards, task
    files, strategies, robot models, experiment configs, perception settings)."""

    max_bytes: int = 4 * 1024 * 1024
    """Largest file read, in bytes (a text, in characters): 4 MiB, some 250 learned models in one policy (the
    pure-Python reader takes ~10 s for that); a guard file has a few kilobytes."""
    max_depth: int = 100
    """Deepest nesting of mappings and sequences (aliases counted as what they stand for); a guard file needs 4."""
    max_alias_expansion: int = 100_000
    """How much all the aliases (``*name``) of a file may stand for together: every value (mapping, sequence or
    scalar) counts 1 and every character of a scalar 1 more, so neither a "billion laughs" file nor an alias to a
    long text repeated many times gets far."""
    max_number_chars: int = 1000
    """Longest text of a number."""
    max_int: int = 2**63
    """Integers must be smaller than this in magnitude."""


LIMITS = YamlLimits()
"""The limits every YAML file is read within."""
PARSED_TEXTS = 64
"""How many parsed texts are remembered (the least recently parsed is forgotten first)."""
MAX_REMEMBERED_BYTES = 256 * 1024
"""Longer texts are parsed every time."""


class YamlFileError(FileProblems):
    """A YAML file that cannot be read or is not well-formed: ``problem`` (``problems`` holds it alone) names the
    file, line and column; the message is that problem."""

    what = "YAML"

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        super().__init__(problem.path, [problem])

    def _message(self) -> str:
        return str(self.problem)


class LineDict(dict):  # type: ignore[type-arg]
    """A mapping read from YAML; ``line_of(key)`` is the 1-based line of the key, ``line`` of the mapping."""

    line: int = 0
    key_lines: dict[Any, int]

    def line_of(self, key: Any) -> int:
        try:
            return self.key_lines.get(key, self.line)
        except TypeError:  # an unhashable "key" asked about
            return self.line


class LineList(list):  # type: ignore[type-arg]
    """A sequence read from YAML; ``line_at(i)`` is the line of item i."""

    line: int = 0
    item_lines: list[int]

    def line_at(self, index: int) -> int:
        return self.item_lines[index] if 0 <= index < len(self.item_lines) else self.line


def _error(node: Node, problem: str) -> ConstructorError:
    return ConstructorError(None, None, problem, node.start_mark)


def _short_tag(tag: str) -> str:
    return "!!" + tag[len("tag:yaml.org,2002:"):] if tag.startswith("tag:yaml.org,2002:") else tag


# --------------------------------------------------------------------------------------------------- values


def _construct_mapping(loader: _LineLoader, node: Node) -> LineDict:
    if not isinstance(node, MappingNode):
        raise _error(node, f"{_short_tag(node.tag)}: expected a mapping, found a {node.id}")
    result = LineDict()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, Hashable):
            raise _error(key_node, f"a key must be a scalar, found a {key_node.id}")
        if key in result:
            raise _error(key_node, f"duplicate key {brief(key)} (first on line {result.key_lines[key]})")
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = key_node.start_mark.line + 1
    return result


def _construct_sequence(loader: _LineLoader, node: Node) -> LineList:
    if not isinstance(node, SequenceNode):
        raise _error(node, f"{_short_tag(node.tag)}: expected a sequence, found a {node.id}")
    result = LineList(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    result.item_lines = [child.start_mark.line + 1 for child in node.value]
    return result


def _scalar(construct: Callable[[SafeConstructor, Node], Any], expected: str, *,
            number: bool = False) -> Callable[[_LineLoader, Node], Any]:
    """A scalar constructor whose bad values (``!!int x``) are errors at their line saying what was expected."""

    def checked(loader: _LineLoader, node: Node) -> Any:
        tag = _short_tag(node.tag)
        if not isinstance(node, ScalarNode):
            raise _error(node, f"{tag}: expected {expected}, found a {node.id}")
        if number and len(node.value) > LIMITS.max_number_chars:
            raise _error(node, f"{tag}: expected {expected} of at most {LIMITS.max_number_chars} characters, found "
                               f"{len(node.value)} characters")
        try:
            value = construct(loader, node)
        except OverflowError as err:
            raise _error(node, f"{tag}: expected {expected} smaller than 2**63 in magnitude, found "
                               f"{brief(node.value)}") from err
        except (ValueError, KeyError, IndexError, TypeError) as err:
            raise _error(node, f"{tag}: expected {expected}, found {brief(node.value)}") from err
        return value

    return checked


def _int(loader: SafeConstructor, node: Node) -> int:
    text = str(node.value).replace("_", "").lstrip("+-")
    if text.startswith(("0b", "0x")):
        digits = text[2:]
    elif ":" in text:
        digits = text.replace(":", "")
    else:
        digits = text
    if len(digits) > 64:  # past 2**63 in any base: refused before converting (no 4300-digit ValueError)
        raise OverflowError(f"{len(digits)} digits")
    value = int(SafeConstructor.construct_yaml_int(loader, node))
    if abs(value) >= LIMITS.max_int:
        raise OverflowError(f"{value.bit_length()} bits")
    return value


def _undefined(loader: _LineLoader, node: Node) -> Any:
    raise _error(node, f"unsupported tag {brief(_short_tag(node.tag), 80)} (plain data only: strings, numbers, "
                       "true/false, null, lists and mappings)")


_PLAIN = "tag:yaml.org,2002:"


class _LineLoader(yaml.SafeLoader):
    """A SafeLoader reading plain data only, with bounded nesting, line numbers on every mapping and sequence."""

    yaml_constructors = {
        _PLAIN + "null": _scalar(SafeConstructor.construct_yaml_null, "null"),
        _PLAIN + "bool": _scalar(SafeConstructor.construct_yaml_bool, "true or false"),
        _PLAIN + "int": _scalar(_int, "an integer", number=True),
        _PLAIN + "float": _scalar(SafeConstructor.construct_yaml_float, "a number", number=True),
        _PLAIN + "str": _scalar(SafeConstructor.construct_yaml_str, "a string"),
        _PLAIN + "seq": _construct_sequence,
        _PLAIN + "map": _construct_mapping,
        None: _undefined,
    }
    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers
                if tag not in (_PLAIN + "timestamp", _PLAIN + "value", _PLAIN + "yaml")]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        """As PyYAML's, refusing to nest deeper than ``LIMITS.max_depth`` (PyYAML would recurse until it crashed)."""
        self._depth += 1
        try:
            if self._depth > LIMITS.max_depth:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {LIMITS.max_depth} levels; expected "
                                                  f"at most {LIMITS.max_depth}",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)  # type: ignore[no-any-return]
        finally:
            self._depth -= 1


class _Measure:
    """Walks the composed node graph once (each node once) and refuses aliases that stand for too much: more than
    ``LIMITS.max_alias_expansion`` values and characters in all, a nesting deeper than ``LIMITS.max_depth``, or a
    node inside itself."""

    def __init__(self) -> None:
        self.memo: dict[int, tuple[int, int]] = {}
        self.open: set[int] = set()
        self.aliased = 0

    def __call__(self, node: Node, depth: int = 1) -> tuple[int, int]:
        """(values and characters the node stands for, its height)."""
        limits = LIMITS
        key = id(node)
        if key in self.open:
            raise _error(node, "an alias refers to the node that contains it")
        if key in self.memo:
            size, height = self.memo[key]
            self.aliased += size
            if self.aliased > limits.max_alias_expansion:
                raise _error(node, f"aliases stand for more than {limits.max_alias_expansion} values and "
                                   "characters; expected fewer or shorter aliases")
            if depth + height - 1 > limits.max_depth:
                raise _error(node, f"nested deeper than {limits.max_depth} levels (through aliases); expected at most "
                                   f"{limits.max_depth}")
            return size, height
        if depth > limits.max_depth:
            raise _error(node, f"nested deeper than {limits.max_depth} levels (through aliases); expected at most "
                                   f"{limits.max_depth}")
        children: list[Node] = []
        if isinstance(node, SequenceNode):
            children = list(node.value)
        elif isinstance(node, MappingNode):
            children = [child for pair in node.value for child in pair]
        self.open.add(key)
        size, height = 1 + (len(node.value) if isinstance(node, ScalarNode) else 0), 1
        for child in children:
            child_size, child_height = self(child, depth + 1)
            size += child_size
            height = max(height, child_height + 1)
        self.open.discard(key)
        self.memo[key] = (size, height)
        return size, height


def _position(text: str, index: int) -> tuple[int, int]:
    """Line and column (from 1) of the character at ``index`` of ``text``."""
    index = max(index, 0)
    return text.count("\n", 0, index) + 1, index - (text.rfind("\n", 0, index) + 1) + 1


_PARSED: OrderedDict[tuple[str, str], Any] = OrderedDict()


def parse_yaml(text: str, path: str | os.PathLike[str] = "<string>") -> Any:
    """Parse YAML text as :func:`load_yaml` does; errors name ``path``. A text parsed before (under the same
    ``path``) is not parsed again: the caller gets its own copy of what was read."""
    key = (os.fspath(path), text)
    if key in _PARSED:
        _PARSED.move_to_end(key)
        return copy.deepcopy(_PARSED[key])
    data = _parse(text, path)
    if len(text) <= MAX_REMEMBERED_BYTES:
        _PARSED[key] = copy.deepcopy(data)
        while len(_PARSED) > PARSED_TEXTS:
            _PARSED.popitem(last=False)
    return data


def compose_yaml(text: str, path: str | os.PathLike[str] = "<string>") -> Node | None:
    """The node graph of YAML text (``None`` for an empty document), within :data:`LIMITS`, nothing constructed:
    for a reader that needs the place of every scalar. Raises :class:`YamlFileError` naming ``path`` as
    :func:`parse_yaml` does."""
    result: Node | None = _read(text, path, construct=False)
    return result


def _parse(text: str, path: str | os.PathLike[str]) -> Any:
    return _read(text, path, construct=True)


def _read(text: str, path: str | os.PathLike[str], *, construct: bool) -> Any:
    """The document of ``text``, constructed into plain data or (``construct=False``) its root node."""
    if len(text) > LIMITS.max_bytes:
        raise YamlFileError(Problem(path, None, None, "", f"cannot read: longer than {LIMITS.max_bytes} characters; "
                                                        "expected a text of at most that size"))
    loader: _LineLoader | None = None
    try:
        loader = _LineLoader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        _Measure()(node)
        return loader.construct_document(node) if construct else node
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (None, None)
        kind = "YAML value" if isinstance(err, ConstructorError) else "YAML syntax"
        raise YamlFileError(Problem(path, line, col, kind, _said(err.problem or err.context))) from None
    except yaml.reader.ReaderError as err:
        line, col = _position(text, err.position)
        raise YamlFileError(Problem(path, line, col, "YAML syntax", f"character #x{err.character:04x} is not "
                                    f"allowed ({err.reason}); expected printable text")) from None
    except yaml.YAMLError as err:
        raise YamlFileError(Problem(path, None, None, "YAML syntax", _said(str(err)))) from None
    finally:
        if loader is not None:
            loader.dispose()


def _said(text: str | None) -> str:
    """What PyYAML said, at most 200 characters."""
    return shorten(text or "not well-formed", 200)


def read_yaml_text(path: str | os.PathLike[str]) -> str:
    """The text of a YAML file of at most ``LIMITS.max_bytes`` bytes of UTF-8; :class:`YamlFileError` otherwise."""
    try:
        return read_text(path, max_bytes=LIMITS.max_bytes)
    except UnreadableFile as err:
        raise YamlFileError(err.problem) from err


def load_yaml(path: str | os.PathLike[str]) -> Any:
    """Load a YAML file with line numbers on every mapping and sequence (safe: no code runs, nothing unbounded)."""
    return parse_yaml(read_yaml_text(path), path)


def load_mapping(path: str | os.PathLike[str], error: Callable[[str, list[Problem]], Exception],
                 not_a_mapping: str) -> Mapping[Any, Any]:
    """The top-level mapping of a YAML file, for a loader whose ``error(path, problems)`` lists its problems: a
    file that cannot be read raises it with :class:`YamlFileError`'s problem, another top level with
    ``FILE:1: not_a_mapping`` (in which ``{found}`` is the type found)."""
    name = str(path)
    try:
        data = load_yaml(path)
    except YamlFileError as err:
        raise error(name, err.problems) from err
    if not isinstance(data, Mapping):
        raise error(name, [Problem(name, 1, None, "", not_a_mapping.format(found=type(data).__name__))])
    return data


def unknown_keys(data: Mapping[Any, Any], known: Sequence[str], problems: Problems, where: str = "") -> list[Any]:
    """Note each key of ``data`` that is not one of ``known`` as ``FILE:LINE: [WHERE: ]unknown key 'x' (did you
    mean 'y'?); expected one of ...`` (:func:`executive.problems.unknown_key`) at its line; returns those keys."""
    unknown = [key for key in data if key not in known]
    for key in unknown:
        problems.problem(line_of(data, key) or None, None, where, unknown_key(key, known, given=data))
    return unknown


def line_of(container: Any, key: Any = None) -> int:
    """Best-effort line of a key (or the container) in a loaded YAML structure."""
    if isinstance(container, LineDict):
        return container.line_of(key) if key is not None else container.line
    if isinstance(container, LineList):
        return container.line_at(key) if isinstance(key, int) else container.line
    return 0
