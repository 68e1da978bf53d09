"""``wrc learn``, ``wrc inspect``, ``wrc decide``: learn a policy from recordings, summarise it, replay observations.

One registration function per command (the ``wrc.commands`` entry points ``learn``, ``inspect``, ``decide``); the
handlers import the learner, the policy reader and the matcher when they run. ``wrc learn`` learns with the skills
installed (:class:`executive.catalogue.InstalledSkills`): a recording calling a skill none installs is an error.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from executive.commands import UsageError, policy_path
from executive.commands.options import (add_agent, add_model, add_output, add_perception, add_policy, add_task,
                                        command)

# ------------------------------------------------------------------------------------------------ learn


def add_learn(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``learn RECORDING... -o POLICY [--separate] [--flicker S]``."""
    p = command(subparsers, "learn", help="learn an ESEC policy from one or more recordings (merged into one model)",
                example="wrc learn out/demo.jsonl -o out/policy.yaml")
    p.add_argument("recordings", nargs="*", metavar="RECORDING",
                   help="recordings (wrc-demo/1 JSON Lines, from wrc record) of the same task")
    add_task(p)
    p.add_argument("--separate", action="store_true",
                   help="one model per recording, side by side, instead of one model merged from all")
    add_output(p, "policy file", (".yaml", ".yml"))
    p.add_argument("--flicker", type=float, default=0.25, metavar="SECONDS",
                   help="relation changes reverting within this time are flicker (default 0.25)")
    add_agent(p)
    p.set_defaults(func=learn_main)
    return p


def learn_main(args: argparse.Namespace) -> int:
    """Learn and write the policy; prints one line per model (standard output) and the file written (standard
    error)."""
    from executive.catalogue import InstalledSkills
    from executive.learning import learn
    from executive.commands.output import write_text
    from executive.policy import policy_file_text

    recordings = _recordings(args.recordings, args.task)
    policy, reports = learn(recordings, flicker_window=args.flicker, separate=args.separate,
                            agent=getattr(args, "agent", None), skills=InstalledSkills())
    for report in reports:
        for warning in report.warnings:
            print(f"warning: {warning}", file=sys.stderr)
    write_text(args.output, policy_file_text(policy, args.output))  # its first line names the schema, for editors
    for model in policy.models:
        print(
            f"{model.name}: {len(model.states)} states, {len(model.transitions)} transitions, "
            f"robot behaviours: {', '.join(model.behaviours) or 'none'}"
        )
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _recordings(recordings: list[str], task: str | None) -> list[str]:
    """The recordings given, or the demonstration shipped for ``--task``; one of the two, not both, not neither."""
    from executive.datafiles import TaskPolicyError, task_file

    if recordings and task is not None:
        raise UsageError(f"give recordings or --task {task}, not both")
    if recordings:
        return recordings
    if task is None:
        raise UsageError("give one or more recordings (wrc record -o FILE makes one), or --task NAME to learn from "
                         "a task's shipped demonstration")
    try:
        demonstration = task_file(task, "demonstration.jsonl")
    except TaskPolicyError as err:
        raise UsageError(str(err)) from err
    if demonstration is None:
        raise UsageError(f"--task {task}: its policy folder ships no demonstration.jsonl; give recordings")
    return [str(demonstration)]


# ------------------------------------------------------------------------------------------------ inspect


def add_inspect(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``inspect POLICY [--json]``."""
    p = command(subparsers, "inspect", help="summarise a policy: its states, transitions and behaviours",
                example="wrc inspect out/policy.yaml --json")
    add_policy(p, positional=True)
    add_task(p)
    add_agent(p)
    p.add_argument("--json", action="store_true", help="one JSON object on standard output (machine-readable)")
    p.set_defaults(func=inspect_main)
    return p


def inspect_summary(path: str) -> dict[str, Any]:
    """The ``--json`` summary: the first model's figures at the top level, every model's under ``models``."""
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
                "finals": list(m.final_states),
                "sources": list(m.sources or (m.source,)),
            }
        )
    first = models[0]
    return {**first, "models": models}


def inspect_main(args: argparse.Namespace) -> int:
    """Print the policy's models: states, transitions, the robot's transitions and what each changes."""
    from executive.policy import load_policy

    path = policy_path(args.policy, args.task, args.agent)
    summary = inspect_summary(path)
    if args.json:
        print(json.dumps(summary))
        return 0
    policy = load_policy(path)
    for m in policy.models:
        sources = m.sources or (m.source,)
        learned = sources[0] if len(sources) == 1 else f"{len(sources)} recordings"
        print(f"model {m.name} (task {m.task}, robot {m.robot}, learned from {learned})")
        print(f"  {len(m.states)} states, {len(m.transitions)} transitions ({len(m.robot_transitions)} by the robot)")
        print(f"  behaviours: {', '.join(m.behaviours) or 'none'}")
        for t in m.robot_transitions:
            added = m.states[t.target].graph.relations - m.states[t.source].graph.relations
            removed = m.states[t.source].graph.relations - m.states[t.target].graph.relations
            change = ", ".join([f"+{r}({a},{b})" for r, a, b in sorted(added)]
                               + [f"-{r}({a},{b})" for r, a, b in sorted(removed)])
            where = sorted({Path(p.recording).stem for p in (t.seen or (t.provenance,))})
            seen = f"   seen {len(t.seen)}x in {', '.join(where)}" if len(sources) > 1 else ""
            print(f"  {t.id}: {t.source} --{t.behaviour}--> {t.target}   [{change}]{seen}")
        if len(sources) > 1:
            print("  learned from: " + ", ".join(sources))
    return 0


# ------------------------------------------------------------------------------------------------ decide


def add_decide(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``decide POLICY OBSERVATIONS [--perception YAML] [--model M] [--json] [--changes-only]``."""
    p = command(subparsers, "decide", help="replay observations against a policy: what would the robot do, and why",
                example="wrc decide out/policy.yaml examples/panel_demo.jsonl --changes-only")
    add_policy(p, positional=True)
    p.add_argument("observations", metavar="OBSERVATIONS",
                   help="a recording-format file: header, then frame records (optional 'observed')")
    add_perception(p)
    add_model(p)
    p.add_argument("--json", action="store_true", help="one JSON line per frame on standard output")
    p.add_argument("--changes-only", action="store_true", help="print only frames where the observation changed")
    add_task(p)
    add_agent(p)
    p.set_defaults(func=decide_main)
    return p


def load_observability(path: str | None, policy: str, task: str, relation_types: Sequence[str]) -> Any:
    """The perceptible relations: the file given, else the policy's default ``perception.yaml``
    (:func:`executive.datafiles.policy_default`), else every relation."""
    from executive.datafiles import policy_default
    from executive.observability import Observability
    from executive.observability import load_observability as load

    if path is None:
        default = policy_default(policy, task, "perception.yaml")
        return load(default) if default else Observability.everything(relation_types)
    return load(path)


def decide_main(args: argparse.Namespace) -> int:
    """Print (or write as JSON) the decision at every frame of the observations."""
    from executive.decision import DecisionMaker
    from executive.observation import Observation
    from executive.policy import load_policy
    from executive.recording import read_recording

    path = policy_path(args.policy, args.task, args.agent)
    policy = load_policy(path)
    model = policy.model(args.model)
    recording = read_recording(args.observations)
    for warning in recording.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    observability = load_observability(args.perception, path, model.task,
                                       list(model.vocabulary.relation_kinds))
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
