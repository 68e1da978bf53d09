"""``wrc viz tree|esec|run`` and ``wrc export``: pictures of a policy and a run, and the tree as BehaviorTree.CPP XML.

:func:`add_viz` and :func:`add_export` are the ``wrc.commands`` entry points ``viz`` and ``export``
(:func:`add_parsers` adds both); each command sets ``func`` taking the parsed arguments and returning an exit code,
and imports the compiler and the pictures when it runs. A user's mistake (a missing file, an unknown extension, a
bad run log) raises ``ValueError``/``FileNotFoundError`` with a message for the CLI to print. The default policy and
guards are found as by every command (``executive.datafiles``: ``shipped_policy``, ``policy_default``). See
``docs/visualisation.md``. The skills a tree calls and what each moves come from the installed ones
(:class:`executive.catalogue.InstalledSkills`, the ``wrc.skills`` entry points).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from executive.commands import add_task_option, policy_path
from executive.commands.viewer_options import add_viewer_options, replay_viewer, wants_viewer
from executive.datafiles import policy_default
from executive.picture import FORMATS, RENDERERS, writable
from executive.timeline import TIMELINE_FORMATS


def _existing(path: str, what: str) -> str:
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path}: no such {what}")
    return path


def _policy(args: argparse.Namespace) -> str:
    """The policy file of ``args``: ``policy``, else ``--task``'s (``--agent``'s in a team), else the default."""
    path = policy_path(args.policy, args.task, getattr(args, "agent", None))
    return _existing(path, "policy file") if args.policy else path


def _load_model(policy: str, model: str | None) -> Any:
    from executive.policy import load_policy

    return load_policy(policy).model(model)


def _skills() -> Any:
    from executive.catalogue import InstalledSkills

    return InstalledSkills()


def _load_guards(path: str | None, model: Any, no_guards: bool, policy: str) -> Any:
    """The guard file given; else ``guards.yaml`` beside the policy, else the one shipped for the model's task
    (:func:`~executive.datafiles.policy_default`); checked against the model. ``None`` with ``--no-guards`` or when
    there is none (said on standard error)."""
    from executive.compiler import guard_schema
    from executive.guards import load_guards

    if no_guards:
        return None
    if path is None:
        default = policy_default(policy, model.task, "guards.yaml")
        if default is None:
            print(f"note: no guards (none beside the policy, none shipped for task {model.task!r}); "
                  "give --guards FILE", file=sys.stderr)
            return None
        path = str(default)
    return load_guards(_existing(path, "guard file"), guard_schema(model, _skills().names()))


def _compile(model: Any, guards: Any) -> Any:
    from executive.compiler import compile_tree

    compiled = compile_tree(model, guards, skills=_skills())
    return getattr(compiled, "root", compiled)


def _check_output(path: str, allowed: tuple[str, ...] = FORMATS) -> Path:
    return writable(path, allowed)[0]


def _report(rendered: Any) -> None:
    print(f"wrote {rendered.path} ({rendered.renderer})")


def cmd_viz_tree(args: argparse.Namespace) -> int:
    from executive.display import render_tree

    target = _check_output(args.output)
    policy = _policy(args)
    model = _load_model(policy, args.model)
    guards = _load_guards(args.guards, model, args.no_guards, policy)
    root = _compile(model, guards)
    statuses = None
    title = f"{model.name}: compiled behaviour tree"
    if (args.at is not None or (args.agent is not None and args.task is None)) and args.runlog is None:
        raise ValueError(f"{'--at' if args.at is not None else '--agent'} needs --runlog: the statuses come from a "
                         "run log")
    if args.runlog is not None:
        from executive.runlog import read_runlog

        log = read_runlog(args.runlog)
        for warning in log.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        log = _one_robot(log, args.agent)
        at = args.at if args.at is not None else log.ticks[-1].t if log.ticks else 0.0
        tick = log.tick_at(at)
        statuses = dict(tick.statuses)
        title += f" at t = {tick.t:g} s (decision {tick.decision}" + (f", active {tick.active})" if tick.active
                                                                          else ")")
    _report(render_tree(root, target, statuses=statuses, title=title, renderer=args.renderer))
    return 0


def _one_robot(log: Any, agent: str | None) -> Any:
    """The part of a run log of the robot ``agent`` (a log several robots wrote needs one named)."""
    agents = log.agents()
    if agent is None and agents:
        raise ValueError(f"{log.path}: the run log holds the robots {', '.join(agents)}; say whose tree with "
                         "--agent NAME")
    if agent is not None and agent not in agents:
        raise ValueError(f"{log.path}: no robot {agent!r} in the run log; "
                         + (f"it holds {', '.join(agents)}" if agents else "it is a single robot's (no --agent)"))
    return log.of(agent) if agent is not None else log


def cmd_viz_esec(args: argparse.Namespace) -> int:
    from executive.esec_picture import render_esec

    target = _check_output(args.output)
    policy = _policy(args)
    model = _load_model(policy, args.model)
    guards = _load_guards(args.guards, model, args.no_guards, policy)
    _report(render_esec(model, target, guards=guards, skills=_skills(), renderer=args.renderer))
    return 0


def cmd_viz_run(args: argparse.Namespace) -> int:
    from executive.runlog import read_runlog
    from executive.timeline import render_run

    if args.output is None and not wants_viewer(args):
        raise ValueError("wrc viz run: give -o PICTURE, --rerun [FILE.rrd] or --rerun-connect ADDR")
    target = _check_output(args.output, TIMELINE_FORMATS) if args.output is not None else None
    log = read_runlog(args.runlog)
    for warning in log.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if target is not None:
        _report(render_run(log, target))
    if wants_viewer(args):
        replay_viewer(args)
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from executive.export import to_btcpp

    if args.output is not None:
        target = Path(args.output)
        if not target.parent.is_dir():
            raise FileNotFoundError(f"cannot write {target}: no directory {target.parent}")
    policy = _policy(args)
    model = _load_model(policy, args.model)
    guards = _load_guards(args.guards, model, args.no_guards, policy)
    root = _compile(model, guards)
    xml = to_btcpp(root, tree_id=model.name, guards=guards, variables=model.variables)
    if args.output is None:
        sys.stdout.write(xml)
    else:
        Path(args.output).write_text(xml, encoding="utf-8")
        print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _policy_options(p: argparse.ArgumentParser, agent: bool = True) -> None:
    p.add_argument("policy", nargs="?", help="policy file (default: the shipped policy, or --task's)")
    add_task_option(p)
    if agent:
        p.add_argument("--agent", metavar="NAME", help="with --task of a team: the robot whose policy")
    p.add_argument("--model", help="which model of the policy (default: the first)")
    p.add_argument("--guards", help="guard file (default: guards.yaml beside the policy, else the one shipped "
                                    "for the policy's task)")
    p.add_argument("--no-guards", action="store_true", help="compile without guards")


def add_parsers(subparsers: Any) -> None:
    """Add ``viz`` (``tree``, ``esec``, ``run``) and ``export`` to the ``wrc`` sub-command collection."""
    add_viz(subparsers)
    add_export(subparsers)


def add_viz(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``viz tree|esec|run``."""
    viz: argparse.ArgumentParser = subparsers.add_parser(
        "viz", help="draw the compiled tree, the ESEC graph or a run (PNG, SVG, DOT)")
    pictures = viz.add_subparsers(dest="viz_command", metavar="PICTURE")
    pictures.required = True
    formats = ", ".join(f".{f}" for f in FORMATS)

    p = pictures.add_parser("tree", help="the compiled behaviour tree, with guard expressions; statuses from a run")
    _policy_options(p, agent=False)
    p.add_argument("-o", "--output", required=True, help=f"picture to write ({formats}, by extension)")
    p.add_argument("--runlog", help="colour the nodes by their statuses in this run log (wrc-run/1)")
    p.add_argument("--at", type=float, metavar="T", help="the time in the run log, seconds (default: its last tick)")
    p.add_argument("--agent", metavar="NAME", help="the robot: whose statuses to show, in a run log several robots "
                                                   "wrote (wrc run --task window_installation), and whose policy "
                                                   "with --task of a team")
    p.add_argument("--renderer", choices=RENDERERS, default="auto",
                   help="auto (Graphviz when installed, else matplotlib), graphviz or matplotlib")
    p.set_defaults(func=cmd_viz_tree)

    p = pictures.add_parser("esec", help="the learned state graph: states, relations, transitions")
    _policy_options(p)
    p.add_argument("-o", "--output", required=True, help=f"picture to write ({formats}, by extension)")
    p.add_argument("--renderer", choices=RENDERERS, default="auto",
                   help="auto (Graphviz when installed, else matplotlib), graphviz or matplotlib")
    p.set_defaults(func=cmd_viz_esec)

    p = pictures.add_parser("run", help="a run's timeline: worker, robot (one lane per robot), waits and why, "
                                        "guards, outcome")
    p.add_argument("runlog", help="run log (wrc-run/1 JSON Lines)")
    p.add_argument("-o", "--output", help="picture to write (.png or .svg)")
    add_viewer_options(p, replay=True)
    p.set_defaults(func=cmd_viz_run)
    return viz


def add_export(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``export POLICY [--format btcpp] [-o FILE]``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "export", help="the compiled tree as BehaviorTree.CPP v4 XML (opens in Groot2)")
    _policy_options(p)
    p.add_argument("--format", choices=("btcpp",), default="btcpp", help="btcpp: BehaviorTree.CPP v4 XML")
    p.add_argument("-o", "--output", help="file to write (default: standard output)")
    p.set_defaults(func=cmd_export)
    return p
