"""``wrc guards check GUARDS.yaml [--policy POLICY | --task NAME]``: check a guard file before anything runs.

Prints ``ok: N guards`` and exits 0 when the file is fine; prints every problem as ``FILE:LINE:COL: ...`` and
exits 2 (bad input, as every ``wrc`` command) when it is not. With ``--policy`` the names in the guards
(variables, entity and relation types, behaviours, transitions) are checked against the policy; without it only
the syntax and the units; ``--task`` checks against the task's shipped policy, and the task's shipped guards when
no file is given. A guard file may also name as a behaviour any installed skill
(:class:`executive.catalogue.InstalledSkills`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from executive.commands import UsageError, plural, policy_path
from executive.commands.options import add_agent, add_policy, add_task, command

if TYPE_CHECKING:
    from executive.guards import GuardSchema

BAD_INPUT = 2
"""The exit status for a guard file or policy that cannot be used."""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``guards check [GUARDS.yaml] [--policy P | --task NAME]`` to an argparse sub-parser collection."""
    parser = command(subparsers, "guards", help="work with guard files (wrc guards check FILE)",
                     example="wrc guards check policies/panel_installation/guards.yaml --policy out/policy.yaml")
    commands = parser.add_subparsers(dest="guards_command", metavar="{check}", required=True)
    check = command(commands, "check", help="check a guard file before anything runs: syntax and units, and with a "
                                            "policy the names",
                    example="wrc guards check --task panel_installation")
    check.add_argument("guards", nargs="?", metavar="GUARDS",
                       help="the guard file (YAML; default with --task: the task's shipped one)")
    add_policy(check)
    add_task(check)
    add_agent(check)
    check.set_defaults(func=check_main)
    return parser


def check_main(args: argparse.Namespace) -> int:
    """``wrc guards check``: 0 and ``ok: N guards`` when the file is fine, 2 and every problem when not."""
    from executive.guards import GuardError, load_guards  # noqa: PLC0415 - the parser is built without the guards

    schema: GuardSchema | None = None
    note = " (syntax and units only; pass --policy to check names)"
    if args.task is not None:
        args.policy = policy_path(args.policy, args.task, args.agent)
        if args.guards is None:
            args.guards = str(Path(args.policy).with_name("guards.yaml"))
    if args.guards is None:
        raise UsageError("give the guard file to check, or --task NAME to check a task's shipped guards")
    if args.policy:
        from executive.catalogue import InstalledSkills  # noqa: PLC0415 - only this command needs the skills
        from executive.policy import schema_from_policy  # noqa: PLC0415 - only this command needs a policy

        try:
            schema = schema_from_policy(args.policy, InstalledSkills().names())
        except Exception as err:  # noqa: BLE001 - any failure to load the policy is reported, not raised
            print(f"{args.policy}: cannot load the policy: {err}", file=sys.stderr)
            return BAD_INPUT
        note = ""
    try:
        guards = load_guards(args.guards, schema)
    except GuardError as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        print(f"{len(err.problems)} problem(s)", file=sys.stderr)
        return BAD_INPUT
    for line in guards.notes:
        print(line)
    print(f"ok: {plural(len(guards), 'guard')}{note}")
    return 0
