"""The box hand-over's episodes: a demonstration by the scripted operator (``wrc record``), and an episode run by the
executive (``wrc run``) — the robot deciding from its own observations, its skills stepped by the runtime.

``wrc record --task box_handover -o demo.jsonl [--subject N] [--seed S]`` and ``wrc run --task box_handover
[--policy FILE] [--subject N] [--seed S] [--log run.jsonl]`` land here through the plugin (:mod:`box_handover.plugin`).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from executive.commands.output import writing
from executive.compiler import CompiledPolicy, compile_tree
from executive.datafiles import policy_default
from executive.guards import load_guards
from executive.learning import DEFAULT_FLICKER_WINDOW
from executive.observability import Observability, load_observability
from executive.policy import guard_schema, load_policy
from executive.recording import RecordingWriter
from executive.runtime import RunLogWriter, RunResult, Runtime
from sim.demonstrator import Call, demonstrate
from sim.runreport import report_run
from sim.siteview import SiteView
from skills import registry

from box_handover.world import RELATION_KINDS, VARIABLES, HandoverWorld, Outcome

POLICY = Path(__file__).resolve().parent / "policy"
"""The shipped demonstration, policy, guards and perception of the task."""
TASK = "box_handover"
ROBOT = "arm"

SCRIPT: tuple[Call, ...] = (
    (ROBOT, "pick", {"object": "box"}),
    (ROBOT, "install", {"object": "box", "target": "shelf_place"}),
    (ROBOT, "release", {}),
    (ROBOT, "retract", {}),
)
"""The scripted operator's calls, in order: the first once the worker presents the box (in the arm's workspace, at rest), each
other once the one before it has ended."""
STILL = 0.01
"""m/s: the presented box counts as at rest (the operator's cue; the policy's guard ``box_still``)."""


# ------------------------------------------------------------------------------------------------ demonstration


def record(world: HandoverWorld, path: str | Path) -> Outcome:
    """Let the scripted operator drive the arm through the hand-over and write the demonstration (``wrc-demo/1``:
    frames at the task's record rate, every call of the operator)."""
    writer = RecordingWriter(path, task=TASK, robot=ROBOT, entities=world.entities, relations=RELATION_KINDS,
                             variables=VARIABLES, scene=TASK, subject=world.subject.index, seed=world.seed)
    return demonstrate(world, writer, SCRIPT, robots={ROBOT: world.robot}, models={ROBOT: world.model},
                       cue=lambda behaviour: _cue(world, behaviour), name_agents=False)


def _cue(world: HandoverWorld, behaviour: str) -> bool:
    """When the operator starts ``behaviour``: the pick once the box is presented and at rest, the others at once."""
    if behaviour != "pick":
        return True
    return ("within", "box", "workspace") in world.ground_truth().relations \
        and world.variables()["box_speed"] <= STILL


# ------------------------------------------------------------------------------------------------ the executive


class RobotView(SiteView):
    """The world as the robot's runtime sees it (``executive.runtime.World``): the relations its perception file
    makes perceptible, the monitored variables, one physics step per control cycle."""

    def __init__(self, world: HandoverWorld, observability: Observability) -> None:
        super().__init__(world, observability, RELATION_KINDS)

    @property
    def robot(self) -> Any:
        return self.world.robot

    def activity(self) -> str | None:
        return f"worker {self.world.worker.phase}"


def compile_policy(policy: str | Path, guards: str | Path | None, perception: str | Path | None,
                   robot: str) -> CompiledPolicy:
    """The policy's model for the arm compiled into a tree, with its guards and what the robot perceives (default:
    the perception file beside the policy, else the shipped one), for the ``robot`` model."""
    model = next((m for m in load_policy(policy).models if m.robot == ROBOT), None)
    if model is None:
        raise ValueError(f"{policy}: no model of the policy is learned for {ROBOT!r}")
    where = perception or policy_default(policy, model.task, "perception.yaml") or POLICY / "perception.yaml"
    skills = registry.SkillRegistry()
    guard_set = load_guards(guards, guard_schema(model, skills.names())) if guards else None
    return compile_tree(model, guard_set, load_observability(where), skills=skills, robot_model=robot,
                        smoothing=DEFAULT_FLICKER_WINDOW)


def run_episode(compiled: CompiledPolicy, world: HandoverWorld, *, log_path: str | Path | None = None,
                log_sink: Any = None, oracle: bool = False, **log_header: Any) -> RunResult:
    """One episode under the executive, at the task's tick rate."""
    compiled.reset()
    log = RunLogWriter(log_path, sink=log_sink, task=TASK, subject=world.subject.index, seed=world.seed,
                       tick_hz=world.task.tick_hz, **log_header)
    view = RobotView(world, compiled.maker.observability)
    return Runtime(compiled, view, tick_hz=world.task.tick_hz, log=log, oracle=oracle).run()


# ------------------------------------------------------------------------------------------------ CLI


def record_main(args: argparse.Namespace) -> int:
    """``wrc record --task box_handover``."""
    with HandoverWorld(args.task, subject=args.subject, seed=args.seed, gui=getattr(args, "gui", False)) as world, \
            writing(args.output, streamed=True) as path:
        outcome = record(world, path)
    verdict = "success" if outcome.success else f"failure ({outcome.reason})"
    print(f"{args.output}: box hand-over, subject {args.subject}, seed {args.seed}: {verdict} at t={outcome.t:.2f} s")
    return 0 if outcome.success else 1


def run_main(args: argparse.Namespace) -> int:
    """``wrc run --task box_handover``: the shipped policy unless ``--policy``; exit 0 when the box is shelved."""
    policy = args.policy or POLICY / "policy.yaml"
    guards = None if args.no_guards else (args.guards or policy_default(policy, TASK, "guards.yaml")
                                          or POLICY / "guards.yaml")
    start = time.perf_counter()
    with HandoverWorld(args.task, subject=args.subject, seed=args.seed, gui=args.gui) as world, \
            writing(args.log, streamed=True) as log_path:
        compiled = compile_policy(policy, guards, args.perception, world.task.robot)
        result = run_episode(compiled, world, log_path=log_path, oracle=not getattr(args, "no_oracle", False),
                             policy=str(policy), guards=str(guards) if guards else None)
    return report_run(result, f"box hand-over, subject {args.subject}, seed {args.seed}", started=start, log=args.log,
                      root=compiled.root, picture=args.picture)
