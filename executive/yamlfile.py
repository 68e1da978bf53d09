"""YAML loading that remembers line numbers, so every error in a file people write can name its line."""

from __future__ import annotations

import os
from typing import Any

import yaml


class LineDict(dict):  # type: ignore[type-arg]
    """A mapping read from YAML; ``line_of(key)`` is the 1-based line of the key, ``line`` of the mapping."""

    line: int = 0
    key_lines: dict[Any, int]

    def line_of(self, key: Any) -> int:
        return self.key_lines.get(key, self.line)


class LineList(list):  # type: ignore[type-arg]
    """A sequence read from YAML; ``line_at(i)`` is the line of item i."""

    line: int = 0
    item_lines: list[int]

    def line_at(self, index: int) -> int:
        return self.item_lines[index] if index < len(self.item_lines) else self.line


class _LineLoader(yaml.SafeLoader):
    pass


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> LineDict:
    result = LineDict()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first on line {result.key_lines[key]})", key_node.start_mark
            )
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = key_node.start_mark.line + 1
    return result


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> LineList:
    result = LineList(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    result.item_lines = [child.start_mark.line + 1 for child in node.value]
    return result


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


class YamlFileError(ValueError):
    """A YAML file that is not well-formed; names the file and line."""


def load_yaml(path: str | os.PathLike[str]) -> Any:
    """Load a YAML file with line numbers on every mapping and sequence (safe loader: no code runs)."""
    try:
        with open(path, encoding="utf-8") as handle:
            return yaml.load(handle, Loader=_LineLoader)  # noqa: S506 - _LineLoader is a SafeLoader
    except OSError as err:
        raise YamlFileError(f"{path}: cannot read: {err.strerror or err}") from err
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f"{mark.line + 1}" if mark is not None else "?"
        raise YamlFileError(f"{path}:{line}: YAML syntax: {err.problem or err.context}") from err
    except yaml.YAMLError as err:
        raise YamlFileError(f"{path}: YAML syntax: {err}") from err


def line_of(container: Any, key: Any = None) -> int:
    """Best-effort line of a key (or the container) in a loaded YAML structure."""
    if isinstance(container, LineDict):
        return container.line_of(key) if key is not None else container.line
    if isinstance(container, LineList):
        return container.line_at(key) if isinstance(key, int) else container.line
    return 0
