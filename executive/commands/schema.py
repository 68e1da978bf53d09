"""``wrc schema``: the JSON Schemas of the files people write (:mod:`executive.schemas`, the ``wrc.schemas`` entry
points). ``wrc schema`` lists them, ``wrc schema NAME`` prints one (JSON on stdout, for an editor or a tool), and
``wrc schema NAME --check FILE...`` validates files against it (needs ``jsonschema``): every problem as
``FILE:LINE: FIELD: expected ..., found ...`` on stderr, exit status 0 when every file conforms, 2 otherwise."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from executive.commands import UsageError
from executive.commands.options import command


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``schema``."""
    p = command(
        subparsers, "schema",
        help="list, print or check against the JSON Schemas of the YAML files (guards, policy, ...)",
        example="wrc schema guards --check policies/panel_installation/guards.yaml",
        description="Without NAME: list the registered schemas. With NAME: print it as JSON. With --check: "
                    "validate YAML files against it (exit 0 when all conform, 2 otherwise). docs/schemas.md says "
                    "how to point an editor at them.")
    p.add_argument("name", nargs="?", metavar="NAME", help="a schema's name (wrc schema lists them)")
    p.add_argument("--check", nargs="+", metavar="FILE", help="YAML files to validate against schema NAME")
    p.set_defaults(func=schema_main)
    return p


def schema_main(args: argparse.Namespace) -> int:
    """List, print or check, as the arguments say."""
    import json

    from executive import schemas

    if args.name is None:
        if args.check:
            raise UsageError("--check needs the schema's NAME: wrc schema NAME --check FILE...")
        for name, ep in schemas.entry_points().items():
            title = ""
            try:
                title = str(schemas.load_schema(name).get("title", ""))
            except schemas.SchemaError as err:
                title = f"(unreadable: {err})"
            print(f"{name:<26} {title}  [{ep.value}]")
        return 0
    try:
        schema = schemas.load_schema(args.name)
    except schemas.SchemaError as err:
        raise UsageError(str(err)) from err
    if not args.check:
        print(json.dumps(schema, indent=2))
        return 0
    try:
        import jsonschema  # noqa: F401, PLC0415 - only --check needs it
    except ImportError as err:
        raise UsageError("--check needs the package 'jsonschema', which is not installed (pip install jsonschema; "
                         "the [test] extra has it)") from err
    bad = 0
    for path in args.check:
        problems = schemas.check_file(schema, path)
        for problem in problems:
            print(problem, file=sys.stderr)
        bad += bool(problems)
        if not problems:
            print(f"{path}: conforms to schema {args.name}")
    return 2 if bad else 0

