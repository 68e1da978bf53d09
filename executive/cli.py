"""The ``wrc`` command line: one parser, one sub-command per job.

Errors in what a user gave (files, names, options) exit with status 2 and a message, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from executive import __version__


class UsageError(Exception):
    """A user-facing error: printed without a traceback."""


USER_ERRORS: tuple[type[BaseException], ...] = (UsageError, ValueError, FileNotFoundError, KeyError, OSError)


# ------------------------------------------------------------------------------------------------ learning


def _cmd_learn(args: argparse.Namespace) -> int:
    from executive.learning import learn
    from executive.policy import save_policy

    policy, reports = learn(args.recordings, flicker_window=args.flicker)
    for report in reports:
        for warning in report.warnings:
            print(f"warning: {warning}", file=sys.stderr)
    save_policy(policy, args.output)
    for model in policy.models:
        print(
            f"{model.name}: {len(model.states)} states, {len(model.transitions)} transitions, "
            f"robot behaviours: {', '.join(model.behaviours) or 'none'}"
        )
    print(f"wrote {args.output}")
    return 0


def _inspect_summary(path: str) -> dict[str, Any]:
    from executive.policy import load_policy

    policy = load_policy(path)
    models = []
    for m in policy.models:
        models.append(
            {
                "name": m.name,
                "states": len(m.states),
                "transitions": len(m.transitions),
                "robot_transitions": len(m.robot_transitions),
                "behaviours": m.behaviours,
                "initial": m.initial,
                "final": m.final,
            }
        )
    first = models[0]
    return {**first, "models": models}


def _cmd_inspect(args: argparse.Namespace) -> int:
    from executive.policy import load_policy

    summary = _inspect_summary(args.policy)
    if args.json:
        print(json.dumps(summary))
        return 0
    policy = load_policy(args.policy)
    for m in policy.models:
        print(f"model {m.name} (task {m.task}, robot {m.robot}, learned from {m.source})")
        print(f"  {len(m.states)} states, {len(m.transitions)} transitions ({len(m.robot_transitions)} by the robot)")
        print(f"  behaviours: {', '.join(m.behaviours) or 'none'}")
        for t in m.robot_transitions:
            added = m.states[t.target].graph.relations - m.states[t.source].graph.relations
            removed = m.states[t.source].graph.relations - m.states[t.target].graph.relations
            change = ", ".join([f"+{r}({a},{b})" for r, a, b in sorted(added)] + [f"-{r}({a},{b})" for r, a, b in sorted(removed)])
            print(f"  {t.id}: {t.source} --{t.behaviour}--> {t.target}   [{change}]")
    return 0


def _load_observability(path: str | None, relation_types: Sequence[str]) -> Any:
    from executive.observability import Observability, load_observability

    if path is None:
        default = _default_perception()
        return load_observability(default) if default else Observability.everything(relation_types)
    return load_observability(path)


def _default_perception() -> str | None:
    from importlib import resources

    candidate = resources.files("policies") / "panel_installation" / "perception.yaml"
    return str(candidate) if candidate.is_file() else None


def _cmd_decide(args: argparse.Namespace) -> int:
    from executive.matching import DecisionMaker, Observation
    from executive.policy import load_policy
    from executive.recording import read_recording

    policy = load_policy(args.policy)
    model = policy.model(args.model)
    recording = read_recording(args.observations)
    for warning in recording.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    observability = _load_observability(args.perception, list(model.vocabulary.relation_kinds))
    maker = DecisionMaker(model, observability)
    vocab = recording.header.vocabulary
    for frame in recording.frames:
        obs = Observation.build(frame.t, frame.relations, vocab, observability, frame.observed)
        decision = maker.decide(obs)
        if args.json:
            print(json.dumps(decision.to_json()))
        elif decision.keyframe or not args.changes_only:
            cands = ", ".join(decision.dynamic) or "-"
            print(f"t={frame.t:8.3f}  static [{', '.join(decision.static)}]  dynamic [{cands}]  -> {decision.behaviour}"
                  + (f"   ({decision.note})" if decision.note else ""))
    return 0


# ------------------------------------------------------------------------------------------------ skills


def _cmd_skills(args: argparse.Namespace) -> int:
    from skills import registry

    for name, description in registry.describe():
        print(f"{name:<16} {description}")
    return 0


# ------------------------------------------------------------------------------------------------ parser


def _optional(module: str, function: str) -> Callable[..., Any] | None:
    """A parser hook from a module that may not be there (the sim's commands need PyBullet)."""
    try:
        return getattr(importlib.import_module(module), function)  # type: ignore[no-any-return]
    except (ImportError, AttributeError):
        return None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wrc",
        description="Learn worker-robot collaboration policies from demonstrations and run them as behaviour trees.",
    )
    parser.add_argument("--version", action="version", version=f"wrc-executive {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("learn", help="learn an ESEC policy from one or more recordings")
    p.add_argument("recordings", nargs="+", help="recordings (wrc-demo/1 JSON Lines)")
    p.add_argument("-o", "--output", required=True, help="policy file to write (YAML)")
    p.add_argument("--flicker", type=float, default=0.25, metavar="SECONDS",
                   help="relation changes reverting within this time are flicker (default 0.25)")
    p.set_defaults(func=_cmd_learn)

    p = sub.add_parser("inspect", help="summarise a policy")
    p.add_argument("policy")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(func=_cmd_inspect)

    p = sub.add_parser("decide", help="replay observations against a policy: what would the robot do, and why")
    p.add_argument("policy")
    p.add_argument("observations", help="a recording-format file: header, then frame records (optional 'observed')")
    p.add_argument("--perception", help="YAML listing the perceptible relations (default: the shipped one)")
    p.add_argument("--model", help="which model of the policy (default: the first)")
    p.add_argument("--json", action="store_true", help="one JSON line per frame")
    p.add_argument("--changes-only", action="store_true", help="print only frames where the observation changed")
    p.set_defaults(func=_cmd_decide)

    p = sub.add_parser("skills", help="list the registered robot skills")
    p.set_defaults(func=_cmd_skills)

    for module, function in (
        ("executive.commands.guards", "add_parser"),
        ("sim.cli_commands", "add_parsers"),
        ("sim.run", "add_parsers"),
        ("sim.experiment.cli", "add_parsers"),
        ("executive.viz_cli", "add_parsers"),
    ):
        hook = _optional(module, function)
        if hook is not None:
            hook(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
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
