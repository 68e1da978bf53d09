"""The project's one YAML reader: safe, bounded, and remembering line numbers so every error can name its line.

:func:`load_yaml` reads any bytes into plain data (mappings, sequences, strings, numbers, booleans, null) or raises
:class:`YamlFileError` naming ``FILE:LINE`` (``FILE:LINE`` and the byte offset for bytes that are not UTF-8).
Nothing a file says can run code, hang the reader or blow up memory:

- the file is at most :data:`MAX_BYTES` long;
- mappings and sequences nest at most :data:`MAX_DEPTH` deep (counting what aliases stand for);
- aliases (``*name``) may stand for at most :data:`MAX_ALIAS_VALUES` values in all (a "billion laughs" file of
  500 bytes fails at once, before anything is built) and may not refer to the node that contains them;
- integers are below ``2**63`` in magnitude, numbers are at most :data:`MAX_NUMBER_CHARS` characters;
- only the plain tags (``!!str``, ``!!int``, ``!!float``, ``!!bool``, ``!!null``, ``!!seq``, ``!!map``) are read;
  a bad value for one of them (``!!int x``, ``!!bool maybe``) or any other tag is an error at its line. Dates are
  read as strings;
- duplicate keys and keys that are not scalars are errors.

Mappings load as :class:`LineDict` and sequences as :class:`LineList` (``dict`` and ``list`` that know their
lines); :func:`line_of` finds the line of a key or an item; :func:`load_mapping` reads a file whose top level must be a
mapping, raising the loader's own error.

A text parsed once is remembered (:data:`PARSED_TEXTS` of them, each at most :data:`MAX_REMEMBERED_BYTES`): parsing
it again hands out a fresh copy of what was read, so an experiment's worker that loads the same robot models,
policies and guards for every episode parses each once (the pure-Python reader is ~15x slower than the copy).
"""

from __future__ import annotations

import copy
import os
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping
from typing import Any

import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from executive.problems import UnreadableFile, brief, read_text

MAX_BYTES = 4 * 1024 * 1024
"""Largest YAML file read (4 MiB: some 250 learned models; the pure-Python reader takes ~10 s for that)."""
MAX_DEPTH = 100
"""Deepest nesting of mappings and sequences."""
MAX_ALIAS_VALUES = 10_000
"""How many values all the aliases of a file may stand for together."""
MAX_NUMBER_CHARS = 1000
"""Longest text of a number."""
MAX_INT = 2**63
"""Integers must be smaller than this in magnitude."""
PARSED_TEXTS = 64
"""How many parsed texts are remembered (the least recently parsed is forgotten first)."""
MAX_REMEMBERED_BYTES = 256 * 1024
"""Longer texts are parsed every time."""


class YamlFileError(ValueError):
    """A YAML file that cannot be read or is not well-formed; the message names the file and line."""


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
        if number and len(node.value) > MAX_NUMBER_CHARS:
            raise _error(node, f"{tag}: expected {expected} of at most {MAX_NUMBER_CHARS} characters, found "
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
    if abs(value) >= MAX_INT:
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
        """As PyYAML's, refusing to nest deeper than :data:`MAX_DEPTH` (PyYAML would recurse until it crashed)."""
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)  # type: ignore[no-any-return]
        finally:
            self._depth -= 1


class _Measure:
    """Walks the composed node graph once (each node once) and refuses aliases that stand for too much: more than
    :data:`MAX_ALIAS_VALUES` values in all, a nesting deeper than :data:`MAX_DEPTH`, or a node inside itself."""

    def __init__(self) -> None:
        self.memo: dict[int, tuple[int, int]] = {}
        self.open: set[int] = set()
        self.aliased = 0

    def __call__(self, node: Node, depth: int = 1) -> tuple[int, int]:
        """(values the node stands for, its height)."""
        key = id(node)
        if key in self.open:
            raise _error(node, "an alias refers to the node that contains it")
        if key in self.memo:
            size, height = self.memo[key]
            self.aliased += size
            if self.aliased > MAX_ALIAS_VALUES:
                raise _error(node, f"aliases stand for more than {MAX_ALIAS_VALUES} values")
            if depth + height - 1 > MAX_DEPTH:
                raise _error(node, f"nested deeper than {MAX_DEPTH} levels (through aliases)")
            return size, height
        if depth > MAX_DEPTH:
            raise _error(node, f"nested deeper than {MAX_DEPTH} levels (through aliases)")
        children: list[Node] = []
        if isinstance(node, SequenceNode):
            children = list(node.value)
        elif isinstance(node, MappingNode):
            children = [child for pair in node.value for child in pair]
        self.open.add(key)
        size, height = 1, 1
        for child in children:
            child_size, child_height = self(child, depth + 1)
            size += child_size
            height = max(height, child_height + 1)
        self.open.discard(key)
        self.memo[key] = (size, height)
        return size, height


def _line_of_position(text: str, position: int) -> int:
    return text.count("\n", 0, max(position, 0)) + 1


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


def _parse(text: str, path: str | os.PathLike[str]) -> Any:
    loader: _LineLoader | None = None
    try:
        loader = _LineLoader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        _Measure()(node)
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f"{mark.line + 1}" if mark is not None else "?"
        kind = "YAML value" if isinstance(err, ConstructorError) else "YAML syntax"
        raise YamlFileError(f"{path}:{line}: {kind}: {_cut(err.problem or err.context)}") from None
    except yaml.reader.ReaderError as err:
        raise YamlFileError(f"{path}:{_line_of_position(text, err.position)}: YAML syntax: character "
                            f"#x{err.character:04x} is not allowed ({err.reason})") from None
    except yaml.YAMLError as err:
        raise YamlFileError(f"{path}: YAML syntax: {_cut(str(err))}") from None
    finally:
        if loader is not None:
            loader.dispose()


def _cut(text: str | None, limit: int = 200) -> str:
    text = text or "not well-formed"
    return text if len(text) <= limit else text[:limit - 3] + "..."


def load_yaml(path: str | os.PathLike[str]) -> Any:
    """Load a YAML file with line numbers on every mapping and sequence (safe: no code runs, nothing unbounded)."""
    try:
        text = read_text(path, max_bytes=MAX_BYTES)
    except UnreadableFile as err:
        raise YamlFileError(str(err)) from err
    return parse_yaml(text, path)


def load_mapping(path: str | os.PathLike[str], error: Callable[[str, list[str]], Exception],
                 not_a_mapping: str) -> Mapping[Any, Any]:
    """The top-level mapping of a YAML file, for a loader whose ``error(path, problems)`` lists ``FILE:LINE: ...``
    problems: a file that cannot be read raises it with :class:`YamlFileError`'s message, another top level with
    ``FILE:1: not_a_mapping`` (in which ``{found}`` is the type found)."""
    name = str(path)
    try:
        data = load_yaml(path)
    except YamlFileError as err:
        raise error(name, [str(err)]) from err
    if not isinstance(data, Mapping):
        raise error(name, [f"{name}:1: " + not_a_mapping.format(found=type(data).__name__)])
    return data


def line_of(container: Any, key: Any = None) -> int:
    """Best-effort line of a key (or the container) in a loaded YAML structure."""
    if isinstance(container, LineDict):
        return container.line_of(key) if key is not None else container.line
    if isinstance(container, LineList):
        return container.line_at(key) if isinstance(key, int) else container.line
    return 0
