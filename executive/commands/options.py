"""The options every ``wrc`` command shares, each defined once: the same flag means the same thing, with the same help
text and its default stated, in every command that takes it (docs/cli.md, "Flags").

Each ``add_*`` function adds one option to a command's parser; :func:`command` adds a command itself, with its one
example as the help's epilog. The simulator's own options (``--camera``, ``--panels``, ``--noise``, ...) are defined
the same way in ``sim.commands``. Option values are checked while they are read (argparse ``type``), so a bad value
is refused before anything is opened, with a message naming the flag.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from executive.commands.output import output_type

__all__ = ["DEFAULT_TASK_NOTE", "Deprecated", "add_agent", "add_guards", "add_log", "add_model", "add_output",
           "add_perception", "add_policy", "add_quiet", "add_seed", "add_subject", "add_task", "command",
           "non_negative_int", "positive_float", "positive_int"]

DEFAULT_TASK_NOTE = "default: the policy's task; without a policy, panel_installation"
"""The default of ``--task`` in a command that reads a policy."""


class Deprecated(argparse.Action):
    """An old spelling of an option: stores into the new one's ``dest`` and says so on standard error."""

    def __init__(self, option_strings: list[str], dest: str, *, instead: str, **kwargs: Any) -> None:
        self.instead = instead
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        import sys  # noqa: PLC0415

        command = " ".join(parser.prog.split()[1:]) or parser.prog
        print(f"warning: wrc {command} {option_string} is deprecated; use {self.instead}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def command(subparsers: Any, name: str, *, help: str, example: str,  # noqa: A002 - argparse's own word
            description: str | None = None) -> argparse.ArgumentParser:
    """Add the command ``name``: its one-line ``help`` (also the description unless one is given) and one
    ``example`` (a whole command line) shown at the end of its ``--help``."""
    import textwrap  # noqa: PLC0415

    text = description or help[:1].upper() + help[1:] + "."
    parser: argparse.ArgumentParser = subparsers.add_parser(
        name, help=help, description=textwrap.fill(text, 100), epilog=f"example:\n  {example}",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    return parser


# ------------------------------------------------------------------------------------------------ value types


def _number(text: str, kind: type, what: str, ok: Any) -> Any:
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text}")
    return value


def non_negative_int(text: str) -> int:
    """An argparse ``type``: an integer >= 0."""
    return int(_number(text, int, "an integer >= 0", lambda v: v >= 0))


def positive_int(text: str) -> int:
    """An argparse ``type``: an integer >= 1."""
    return int(_number(text, int, "an integer >= 1", lambda v: v >= 1))


def positive_float(text: str) -> float:
    """An argparse ``type``: a finite number > 0."""
    return float(_number(text, float, "a number > 0", lambda v: 0 < v < float("inf")))


# ------------------------------------------------------------------------------------------------ the options


def add_task(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    """``--task NAME|PATH``: the task (a shipped name or a task YAML); its shipped policy, guards and perception are
    the defaults of the options that take them."""
    stated = f"default: {default}" if default else DEFAULT_TASK_NOTE
    parser.add_argument("--task", metavar="NAME|PATH", default=default,
                        help="the task: a shipped task name or a task YAML (wrc tasks lists them); its shipped "
                             f"policy, guards and perception are the defaults ({stated})")


POLICY_HELP = ("policy file (YAML, from wrc learn; default: the --task's shipped policy, else panel_installation's; "
               "wrc guards check without either checks syntax and units only)")


def add_policy(parser: argparse.ArgumentParser, *, positional: bool = False) -> None:
    """The policy file: ``POLICY`` (positional, in the commands about a policy) or ``--policy FILE``."""
    if positional:
        parser.add_argument("policy", nargs="?", metavar="POLICY", help=POLICY_HELP)
    else:
        parser.add_argument("--policy", metavar="FILE", help=POLICY_HELP)


def add_agent(parser: argparse.ArgumentParser) -> None:
    """``--agent NAME``: one robot of a team."""
    parser.add_argument("--agent", metavar="NAME",
                        help="one robot of a team (e.g. window_installation's ugv or arm): whose policy to learn from "
                             "a recording of several, whose shipped policy with --task, whose part of a run log "
                             "several robots wrote (default: the recording's robot; a team's run log needs one)")


def add_model(parser: argparse.ArgumentParser) -> None:
    """``--model NAME``: one model of a policy of several."""
    parser.add_argument("--model", metavar="NAME", help="which model of the policy (default: the first)")


def add_guards(parser: argparse.ArgumentParser, *, no_guards: bool = True) -> None:
    """``--guards FILE`` (and ``--no-guards``)."""
    parser.add_argument("--guards", metavar="FILE",
                        help="guard file (YAML; default: guards.yaml beside the policy, else the task's shipped one)")
    if no_guards:
        parser.add_argument("--no-guards", action="store_true",
                            help="no guards at all (unsafe near people: for experiments and pictures only)")


def add_perception(parser: argparse.ArgumentParser) -> None:
    """``--perception FILE``: the relations the robot can perceive."""
    parser.add_argument("--perception", metavar="FILE",
                        help="perceptible relations (YAML; default: perception.yaml beside the policy, else the "
                             "task's shipped one, else every relation)")


def add_seed(parser: argparse.ArgumentParser) -> None:
    """``--seed N``."""
    parser.add_argument("--seed", type=non_negative_int, default=0, metavar="N",
                        help="seed of the episode's randomness, an integer >= 0 (default 0)")


def add_subject(parser: argparse.ArgumentParser) -> None:
    """``--subject N``."""
    parser.add_argument("--subject", type=non_negative_int, default=0, metavar="N",
                        help="index of the simulated worker, an integer >= 0: their body, pace and strategy are "
                             "drawn from it (default 0)")


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``--quiet``."""
    parser.add_argument("--quiet", action="store_true",
                        help="no progress output (progress goes to standard error; results to standard output)")


def add_log(parser: argparse.ArgumentParser, *, write: bool, default: str | None = None,
            required: bool = False) -> None:
    """``--log FILE``: a run log (wrc-run/1 JSON Lines), the one a command writes (``write``) or reads."""
    if write:
        text = "run log to write (wrc-run/1 JSON Lines; replaced when the command ends, kept when it is refused"
        text += f"; default {default})" if default else ")"
        parser.add_argument("--log", metavar="FILE", default=default, required=required,
                            type=output_type("--log", (".jsonl",)), help=text)
    else:
        parser.add_argument("--log", metavar="FILE", required=required,
                            help="run log to read (wrc-run/1 JSON Lines, from wrc run --log)")


def add_output(parser: argparse.ArgumentParser, what: str, suffixes: Sequence[str] | None, *,
               required: bool = True, default: str | None = None) -> None:
    """``-o/--output FILE``: the file the command makes (``what``), of one of ``suffixes`` (None: any)."""
    kinds = f" ({', '.join(suffixes)})" if suffixes else ""
    stated = f"; default {default}" if default else ""
    parser.add_argument("-o", "--output", metavar="FILE", required=required, default=default,
                        type=output_type("-o", suffixes),
                        help=f"{what} to write{kinds}; replaced when the command ends, kept when it is "
                             f"refused{stated}")
