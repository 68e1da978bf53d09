"""The JSON Schemas (draft 2020-12) of the files people write, found through the ``wrc.schemas`` entry points.

An entry point's name is the schema's name (``guards``, ``policy``, ``experiment``, ``panel_installation.task``,
...); its value is ``package:resource.json`` (a package-data file beside the loader) or ``module:attribute`` (a
mapping, or a function returning one). A task plugin ships the schemas of its own files in its own
``pyproject.toml``, so nothing here names the simulator or a task::

    [project.entry-points."wrc.schemas"]
    box_handover.task = "box_handover:task.schema.json"

:func:`check_file` validates a YAML file against a schema with ``jsonschema`` (an optional dependency, the
``[test]`` extra) and returns its problems as ``FILE:LINE: FIELD: expected ..., found ...``. A file is read as its
loader reads it (:mod:`executive.yamlfile`), except that keys stay the text they are written as (YAML 1.1 reads
a bare ``on:`` key as true; an editor's language server, and JSON, read ``"on"``).

:func:`modeline` is the first line a YAML file carries so that an editor with ``yaml-language-server`` (VS Code's
YAML extension, Neovim, Helix, ...) completes and checks it against its schema (docs/schemas.md).
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata as metadata
import json
import os
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from executive.problems import Problem, brief
from executive.yamlfile import YamlFileError, compose_yaml, read_yaml_text

GROUP = "wrc.schemas"
"""The entry-point group of the schemas: name = the schema, value = ``package:file.schema.json`` or
``module:attribute``."""
MODELINE = "# yaml-language-server: $schema="
"""How a YAML file names its schema for an editor (the first line of every shipped YAML file)."""
MAX_PROBLEMS = 100
"""Problems reported for one file."""
_MERGE = "tag:yaml.org,2002:merge"


class SchemaError(LookupError):
    """A schema that is not registered or cannot be read: the message names it and the known ones."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def entry_points(eps: Iterable[metadata.EntryPoint] | None = None) -> dict[str, metadata.EntryPoint]:
    """The registered schemas by name (default: the ``wrc.schemas`` group installed), sorted, the first of each
    name kept."""
    if eps is None:
        if not _INSTALLED:
            _INSTALLED.update(entry_points(metadata.entry_points(group=GROUP)))
        return dict(_INSTALLED)
    found: dict[str, metadata.EntryPoint] = {}
    for ep in eps:
        found.setdefault(ep.name, ep)
    return dict(sorted(found.items()))


_INSTALLED: dict[str, metadata.EntryPoint] = {}
"""The installed schemas, read once per process (reading the installed packages' metadata takes a while)."""


def names() -> list[str]:
    """The names of the registered schemas, sorted."""
    return list(entry_points())


def _entry_point(name: str) -> metadata.EntryPoint:
    eps = entry_points()
    if name not in eps:
        close = difflib.get_close_matches(name, list(eps), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise SchemaError(f"no schema {name!r}{hint}; known: {', '.join(eps) or 'none'} (entry-point "
                          f"group {GROUP})")
    return eps[name]


def schema_file(name: str) -> Path | None:
    """The file of schema ``name`` when it is a package-data file (``package:resource.json``), else None."""
    package, _, resource = _entry_point(name).value.partition(":")
    if not resource.endswith(".json"):
        return None
    try:
        path = Path(str(resources.files(package.strip()) / resource.strip()))
    except (ImportError, TypeError) as err:
        raise SchemaError(f"schema {name!r}: cannot find package {package.strip()!r}: {err}") from err
    return path


def load_schema(name: str) -> dict[str, Any]:
    """The schema registered as ``name``; :class:`SchemaError` naming the known ones when there is none."""
    ep = _entry_point(name)
    path = schema_file(name)
    if path is not None:
        try:
            schema = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise SchemaError(f"schema {name!r} ({ep.value}): cannot read {path}: {err}") from err
    else:
        module_name, _, attribute = ep.value.partition(":")
        try:
            value = getattr(importlib.import_module(module_name.strip()), attribute.strip())
        except (ImportError, AttributeError) as err:
            raise SchemaError(f"schema {name!r} ({ep.value}) cannot be loaded: {err}") from err
        schema = value() if callable(value) else value
    if not isinstance(schema, Mapping):
        raise SchemaError(f"schema {name!r} ({ep.value}) is a {type(schema).__name__}; expected a JSON object")
    return dict(schema)


def modeline(schema: str | os.PathLike[str], target: str | os.PathLike[str]) -> str:
    """The first line naming ``schema`` (a schema file) for a YAML file to be written at ``target``: the path
    relative to the target's folder, so the line stays right when the two move together (a checkout)."""
    relative = os.path.relpath(os.path.abspath(schema), os.path.dirname(os.path.abspath(target)))
    return MODELINE + Path(relative).as_posix()


def named_schema(path: str | os.PathLike[str]) -> Path | None:
    """The schema file a YAML file's first line names (``# yaml-language-server: $schema=...``), or None."""
    try:
        with open(path, encoding="utf-8") as handle:
            first = handle.readline().strip()
    except (OSError, UnicodeDecodeError):
        return None
    if not first.startswith(MODELINE):
        return None
    return (Path(path).parent / first[len(MODELINE):].strip()).resolve()


# ------------------------------------------------------------------------------------------------ checking


def _plain(node: yaml.Node, place: tuple[Any, ...], lines: dict[tuple[Any, ...], int],
           construct: yaml.constructor.SafeConstructor) -> Any:
    """The data of a composed YAML node, keys as their text; ``lines`` gets the line of every place."""
    lines.setdefault(place, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key, value in node.value:
            if key.tag == _MERGE:
                merged = value.value if isinstance(value, yaml.SequenceNode) else [value]
                for part in merged:
                    data = _plain(part, place, lines, construct)
                    if isinstance(data, dict):
                        out.update({k: v for k, v in data.items() if k not in out})
                continue
            text = key.value if isinstance(key, yaml.ScalarNode) else str(_plain(key, place, {}, construct))
            lines[(*place, text)] = key.start_mark.line + 1
            out[text] = _plain(value, (*place, text), lines, construct)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_plain(item, (*place, i), lines, construct) for i, item in enumerate(node.value)]
    return construct.construct_object(node)


def read_for_schema(path: str | os.PathLike[str]) -> tuple[Any, dict[tuple[Any, ...], int]]:
    """A YAML file's data as a schema sees it and the line of every place in it (a tuple of keys and indices);
    raises :class:`executive.yamlfile.YamlFileError` for a file that cannot be read."""
    text = read_yaml_text(path).replace("\r\n", "\n").replace("\r", "\n")
    root = compose_yaml(text, path)
    lines: dict[tuple[Any, ...], int] = {}
    if root is None:
        return None, lines
    return _plain(root, (), lines, yaml.constructor.SafeConstructor()), lines


def _field(place: Iterable[Any]) -> str:
    """``a.b[2].c`` for a place in a file (``(top level)`` for none)."""
    out = ""
    for part in place:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _expected(error: Any) -> str:
    """What a jsonschema error says was expected, in the words of the loaders' messages."""
    keyword, value = error.validator, error.validator_value
    if keyword in ("anyOf", "oneOf", "pattern") and error.schema.get("description"):
        return str(error.schema["description"])
    if keyword == "additionalProperties" and isinstance(error.schema.get("properties"), Mapping):
        return f"one of the keys {', '.join(error.schema['properties'])}"
    if keyword == "enum" and "propertyNames" in error.relative_schema_path:
        return "one of the keys " + ", ".join(map(str, value))
    if keyword == "enum":
        return "one of " + ", ".join(map(str, value))
    if keyword == "const":
        return repr(value)
    if keyword == "type":
        kinds = value if isinstance(value, list) else [value]
        words = {"object": "a mapping", "array": "a list", "string": "text", "number": "a number",
                 "integer": "an integer", "boolean": "true or false", "null": "nothing"}
        return " or ".join(words.get(k, k) for k in kinds)
    if keyword in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        sign = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}[keyword]
        return f"a value {sign} {value}"
    if keyword in ("minItems", "maxItems"):
        return f"{'at least' if keyword == 'minItems' else 'at most'} {value} items"
    if keyword in ("minProperties", "maxProperties"):
        return f"{'at least' if keyword == 'minProperties' else 'at most'} {value} keys"
    if keyword == "minLength":
        return "a non-empty text"
    if keyword == "pattern" and "propertyNames" in error.relative_schema_path:
        return f"a name matching {value}"
    if keyword == "pattern":
        return f"text matching {value}"
    return str(error.message)


def _found(error: Any) -> str:
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        known = error.schema.get("properties", {})
        extra = [k for k in error.instance if k not in known]
        return ", ".join(brief(k) for k in extra[:5]) or brief(error.instance)
    return brief(error.instance)


def _deepest(error: Any) -> Any:
    """The most telling of an ``anyOf``/``oneOf`` error's alternatives, down the tree: the one alternative of the
    instance's own type when there is one, else the error itself when its schema says what it wants (a
    ``description``), else jsonschema's best match."""
    from jsonschema.exceptions import best_match

    while error.validator in ("anyOf", "oneOf") and error.context:
        branches: dict[Any, list[Any]] = {}
        for sub in error.context:
            branches.setdefault(sub.relative_schema_path[0], []).append(sub)
        fitting = [subs for subs in branches.values()
                   if not any(list(e.relative_schema_path)[1:] == ["type"] and not e.relative_path for e in subs)]
        if len(fitting) != 1 and error.schema.get("description"):
            break
        better = best_match(fitting[0] if len(fitting) == 1 else error.context)
        if better is None or better is error:
            break
        error = better
    return error


def check_data(schema: Mapping[str, Any], data: Any, path: str,
               lines: Mapping[tuple[Any, ...], int] | None = None) -> list[Problem]:
    """The problems of ``data`` (read from ``path``) against ``schema``: one per place, in the file's order, each
    ``FILE:LINE: FIELD: expected ..., found ...``. Needs ``jsonschema``."""
    lines = lines or {}
    problems: dict[tuple[Any, ...], Problem] = {}
    for error in sorted(_validator(schema).iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path]):
        error = _deepest(error) if error.validator in ("anyOf", "oneOf") else error
        place = tuple(error.absolute_path)
        if "propertyNames" in error.relative_schema_path:  # a key that may not be there: the place is the key
            place = (*place, error.instance)
        elif error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
            known = error.schema.get("properties", {})
            extra = [k for k in error.instance if k not in known]
            place = (*place, extra[0]) if extra else place
        if error.validator == "required" and isinstance(error.instance, Mapping):  # each missing key, at its parent
            for key in (k for k in error.validator_value if k not in error.instance):
                line = _line(lines, place)
                problems.setdefault((*place, key), Problem(path, line, None, _field((*place, key)),
                                                           "expected this key (it is required), found nothing"))
        else:
            problems.setdefault(place, Problem(path, _line(lines, place), None, _field(place),
                                               f"expected {_expected(error)}, found {_found(error)}"))
        if len(problems) >= MAX_PROBLEMS:
            break
    return sorted(problems.values(), key=lambda p: (p.line or 0, p.field))


def _line(lines: Mapping[tuple[Any, ...], int], place: tuple[Any, ...]) -> int | None:
    """The line of ``place``, or of the nearest enclosing place the file has."""
    return next((lines[place[:n]] for n in range(len(place), -1, -1) if place[:n] in lines), None)


_VALIDATORS: dict[str, Any] = {}


def _validator(schema: Mapping[str, Any]) -> Any:
    """A draft 2020-12 validator of ``schema`` (made once per schema text)."""
    import jsonschema

    key = json.dumps(schema, sort_keys=True)
    if key not in _VALIDATORS:
        jsonschema.Draft202012Validator.check_schema(schema)
        _VALIDATORS[key] = jsonschema.Draft202012Validator(schema)
    return _VALIDATORS[key]


def check_file(schema: Mapping[str, Any], path: str | os.PathLike[str]) -> list[Problem]:
    """The problems of the YAML file ``path`` against ``schema`` (a file that is not well-formed YAML is one
    problem, at its line). Needs ``jsonschema``."""
    try:
        data, lines = read_for_schema(path)
    except YamlFileError as err:
        return list(err.problems)
    return check_data(schema, data, str(path), lines)
