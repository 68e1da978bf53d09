"""The ``wrc`` command line: one parser, one sub-command per job.

The commands are not listed here: each registers through the ``wrc.commands`` entry-point group (``pyproject.toml``;
see :mod:`executive.commands`), the way skills do through ``wrc.skills``. Building the parser imports only the light
registration functions; a command's handler imports what it needs when it runs. An entry point that cannot be
loaded (a missing dependency) still appears in the help, marked unavailable, and running it says what is missing.

Errors in what a user gave (files, names, options) exit with status 2 and a message, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib.metadata as metadata
import sys
from collections.abc import Iterable, Sequence

from executive import __version__
from executive.commands import Handler, UsageError, missing

__all__ = ["GROUP", "USER_ERRORS", "UsageError", "build_parser", "command_entry_points", "main"]

GROUP = "wrc.commands"
"""The entry-point group of the commands: name = the command, value = ``module:add`` (``add(subparsers)``)."""
HELP_ORDER = ("learn", "inspect", "decide", "skills", "guards", "robot", "tasks", "record", "snapshot", "run",
              "experiment", "viz", "export", "export-run")
"""The order of the help's command list, from learning to running to pictures; other commands follow by name."""
USER_ERRORS: tuple[type[BaseException], ...] = (UsageError, ValueError, FileNotFoundError, KeyError, OSError)


def command_entry_points(entry_points: Iterable[metadata.EntryPoint] | None = None) -> list[metadata.EntryPoint]:
    """The command entry points (default: the ``wrc.commands`` group installed), one per name, in help order."""
    eps: dict[str, metadata.EntryPoint] = {}
    for ep in metadata.entry_points(group=GROUP) if entry_points is None else entry_points:
        eps.setdefault(ep.name, ep)
    rank = {name: i for i, name in enumerate(HELP_ORDER)}
    return sorted(eps.values(), key=lambda ep: (rank.get(ep.name, len(rank)), ep.name))


def _unavailable(name: str, error: UsageError) -> Handler:
    """The handler of a command whose entry point failed to load: it says why."""

    def run(args: argparse.Namespace) -> int:
        raise error

    run.__qualname__ = run.__name__ = f"unavailable[{name}]"
    return run


def _add_unavailable(sub: argparse._SubParsersAction, ep: metadata.EntryPoint,  # type: ignore[type-arg]
                     err: Exception) -> None:
    """List a command whose entry point cannot be loaded; running it (with any arguments) prints the reason."""
    module = err.name if isinstance(err, ModuleNotFoundError) and err.name else None
    if isinstance(err, ImportError):
        error = missing(ep.value, err)
    else:
        error = UsageError(f"this command cannot be loaded (entry point {ep.name} = {ep.value}): "
                           f"{type(err).__name__}: {err}")
    why = f"needs the module {module!r}, which is not installed" if module else f"{type(err).__name__}: {err}"
    p = sub.add_parser(ep.name, help=f"(unavailable: {why})", add_help=False)
    p.set_defaults(func=_unavailable(ep.name, error), unavailable_command=True)


def build_parser(entry_points: Iterable[metadata.EntryPoint] | None = None) -> argparse.ArgumentParser:
    """The ``wrc`` parser with every command of ``entry_points`` (default: the installed ``wrc.commands``)."""
    parser = argparse.ArgumentParser(
        prog="wrc",
        description="Learn worker-robot collaboration policies from demonstrations and run them as behaviour trees.",
    )
    parser.add_argument("--version", action="version", version=f"wrc-executive {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for ep in command_entry_points(entry_points):
        try:
            add = ep.load()
        except Exception as err:  # noqa: BLE001 - a command that cannot load is listed and explains itself
            _add_unavailable(sub, ep, err)
            continue
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None, *, entry_points: Iterable[metadata.EntryPoint] | None = None) -> int:
    """Run ``wrc`` with ``argv`` (default: the process's arguments); returns the exit status."""
    eps = command_entry_points(entry_points)
    if not eps:
        print(f"wrc: error: no commands are registered (entry-point group {GROUP}); is wrc-executive installed? "
              "(pip install -e .)", file=sys.stderr)
        return 2
    parser = build_parser(eps)
    args, extra = parser.parse_known_args(argv)
    if extra and not getattr(args, "unavailable_command", False):
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        print(f"wrc {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
