"""Sub-commands of ``wrc``: each registers through the ``wrc.commands`` entry-point group (``pyproject.toml``).

An entry point's name is the command's name; it points at a function ``add(subparsers)`` that adds that command to
the ``wrc`` parser and sets ``func`` (parsed arguments -> exit code). Building the parser imports every such
function, so a module holding them stays light (argparse and constants): the handler imports what the command
needs when it runs. :func:`handler` makes that explicit for a handler in another module::

    def add_run(subparsers):
        p = subparsers.add_parser("run", help="...")
        ...
        p.set_defaults(func=handler("sim.taskplugin:run_main"))    # sim.taskplugin is imported by `wrc run` only

A handler whose module cannot be imported (a dependency missing) raises :class:`MissingDependency` naming it, which
``wrc`` prints as an error with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable

Handler = Callable[[argparse.Namespace], int]


class UsageError(Exception):
    """A user-facing error: printed without a traceback, exit status 2."""


class MissingDependency(UsageError):
    """A command cannot run because a module it needs cannot be imported."""


def missing(importing: str, err: ImportError) -> MissingDependency:
    """The error for a command whose module ``importing`` failed to import with ``err``, naming what is missing."""
    name = err.name if isinstance(err, ModuleNotFoundError) and err.name else None
    if name is None:
        return MissingDependency(f"this command cannot import {importing}: {err}")
    return MissingDependency(f"this command needs the module {name!r}, which is not installed (importing "
                             f"{importing}); install it (pip install -e . installs every dependency)")


def handler(target: str) -> Handler:
    """The function ``target`` (``"module:function"``) as a command handler, imported when the command runs."""
    module_name, _, function = target.partition(":")

    def run(args: argparse.Namespace) -> int:
        try:
            module = importlib.import_module(module_name)
        except ImportError as err:
            raise missing(module_name, err) from err
        return int(getattr(module, function)(args) or 0)

    run.__qualname__ = run.__name__ = f"handler[{target}]"
    return run


def plural(n: int, singular: str, many: str | None = None) -> str:
    """``1 guard``, ``2 guards``, ``1 policy``, ``3 policies``: ``n`` and the noun that agrees with it."""
    return f"{n} {singular if n == 1 else many or singular + 's'}"


def policy_path(policy: str | None, task: str | None, agent: str | None = None) -> str:
    """The policy a command works on: the file given, else the one shipped for ``--task`` (the ``agent``'s in a
    team's folder), else the default shipped policy; a file and ``--task`` together are a :class:`UsageError`."""
    from executive.datafiles import TaskPolicyError, shipped_policy, task_policy  # noqa: PLC0415 - when run

    if policy is not None and task is not None:
        raise UsageError(f"give a policy file ({policy}) or --task {task}, not both")
    if policy is not None:
        return policy
    try:
        return str(task_policy(task, agent) if task is not None else shipped_policy())
    except (TaskPolicyError, FileNotFoundError) as err:
        raise UsageError(str(err)) from err
