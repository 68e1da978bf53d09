"""The simulator's ``wrc`` commands: ``record``, ``snapshot``, ``run``, ``experiment`` (``wrc.commands`` entry points).

Registration only, and light: building the ``wrc`` parser imports this module and nothing of PyBullet. Each command's
handler is imported when it runs (``sim.taskplugin`` for record, snapshot and run, which hand over to the ``--task``'s
plugin; ``sim.experiment.cli`` for experiment); without PyBullet they say so and exit 2.

``--camera`` is the camera model (``segmentation`` or ``frustum``) in ``record`` and ``run``; ``--perception`` is
the file of perceptible relations in ``run`` (and ``decide``). ``record --perception MODE`` is the old spelling of
``record --camera MODE`` and still works (hidden from the help).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from executive.attempts import DEFAULT_MAX_ATTEMPTS
from executive.commands import handler

CAMERAS = ("segmentation", "frustum", "raycast")
"""The camera models of ``sim.panel_installation.perception.Perception``."""
DEFAULT_TASK = "panel_installation"
"""The task of ``record``, ``snapshot`` and ``run`` without ``--task`` (``wrc tasks`` lists the installed ones)."""

class _Deprecated(argparse.Action):
    """An old spelling of an option: stores into the new one's ``dest`` and says so on standard error."""

    def __init__(self, option_strings: list[str], dest: str, *, instead: str, **kwargs: Any) -> None:
        self.instead = instead
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        parser_name = parser.prog.split()[-1]
        print(f"warning: wrc {parser_name} {option_string} is deprecated; use {self.instead}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def _fault(text: str) -> Any:
    """``--fault KIND:DURING[:AFTER[:SECONDS]]`` as a ``sim.faults.Fault`` (imported only when the option is given)."""
    from sim.faults import Fault

    try:
        return Fault.parse(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


STRATEGY_HELP = ("override the subject's strategy: a shipped name (panel_first, panel_and_gun, two_then_two) or a "
                 "strategy YAML")


def add_record(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``record``: a simulated demonstration."""
    rec: argparse.ArgumentParser = subparsers.add_parser(
        "record", help="record a simulated demonstration (wrc-demo/1 JSON Lines)")
    rec.add_argument("--subject", type=int, default=0, help="subject index (its human variety is drawn from it)")
    rec.add_argument("--strategy", metavar="NAME|PATH", help=STRATEGY_HELP)
    rec.add_argument("--panels", type=int, help="number of panels (1..4; default: the task's)")
    rec.add_argument("--seed", type=int, default=0, help="seed of the episode's randomness")
    rec.add_argument("--task", default=DEFAULT_TASK, help="task name or YAML path")
    rec.add_argument("-o", "--output", required=True, help="recording to write (.jsonl)")
    rec.add_argument("--interactive", action="store_true",
                     help="you are the operator: type g (grasp), p (position), r (release), b (reposition), q + Enter")
    rec.add_argument("--gui", action="store_true", help="open the PyBullet GUI")
    rec.add_argument("--no-observation", action="store_true", help="do not record the robot's observations")
    rec.add_argument("--camera", choices=CAMERAS, help="camera model")
    rec.add_argument("--perception", dest="camera", choices=CAMERAS, action=_Deprecated, instead="--camera",
                     help=argparse.SUPPRESS)
    rec.add_argument("--noise", type=float, nargs=2, metavar=("MISS", "FALSE"), help="perception error rates")
    rec.add_argument("--plain", action="store_true", help="a clean subject: no rollback, mistake or hesitation")
    rec.add_argument("--fault", action="append", type=_fault, metavar="KIND:DURING[:AFTER[:SECONDS]]",
                     help="inject a fault as in experiments (repeatable; kinds: suction_loss, blackout, unreachable), "
                          "e.g. suction_loss:position:2.0: the cup lets go 2 s into position (a recovery "
                          "demonstration: the worker brings the panel again, the operator receives it again)")
    rec.set_defaults(func=handler("sim.taskplugin:record_main"))
    return rec


def add_snapshot(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``snapshot``: pictures of the scene and the camera's view."""
    snap: argparse.ArgumentParser = subparsers.add_parser(
        "snapshot", help="render the scene and the robot camera's view to PNG")
    snap.add_argument("-o", "--output", default="scene.png", help="scene picture (PNG)")
    snap.add_argument("--camera-view", help="also write the robot camera's view (PNG)")
    snap.add_argument("--panels", type=int, help="number of panels")
    snap.add_argument("--task", default=DEFAULT_TASK, help="task name or YAML path")
    snap.add_argument("--replay", help="re-run a recording (its subject and seed) and write PNG frames")
    snap.add_argument("--frames", default="frames", help="folder for --replay frames")
    snap.add_argument("--every", type=float, default=2.0, help="seconds of sim time between --replay frames")
    snap.set_defaults(func=handler("sim.taskplugin:snapshot_main"))
    return snap


def add_run(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``run``: the executive against the simulated world."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "run", help="run the executive against the simulated world (headless by default)")
    p.add_argument("--task", default=DEFAULT_TASK, help="task name or YAML path (window_installation: two robots, each "
                                                    "with its own policy)")
    p.add_argument("--agent-policy", action="append", metavar="AGENT=FILE",
                   help="with a task of several robots: the policy of one of them (default: the shipped ones)")
    p.add_argument("--policy", help="policy file (default: the shipped panel-installation policy)")
    p.add_argument("--guards", help="guard file (default: the shipped guards.yaml)")
    p.add_argument("--no-guards", action="store_true", help="run without guards (unsafe: for experiments only)")
    p.add_argument("--perception", help="perceptible relations YAML (default: the shipped perception.yaml)")
    p.add_argument("--model", help="which model of the policy (default: the first)")
    p.add_argument("--panels", type=int, default=1, help="number of panels (1..4)")
    p.add_argument("--subject", type=int, default=0, help="subject index of the simulated worker")
    p.add_argument("--strategy", metavar="NAME|PATH", help=STRATEGY_HELP)
    p.add_argument("--plain", action="store_true", help="a clean subject: no rollback, mistake or hesitation")
    p.add_argument("--seed", type=int, default=0, help="seed of the episode's randomness")
    p.add_argument("--tick-hz", type=float, default=30.0, help="tree tick rate (default 30)")
    p.add_argument("--camera", choices=CAMERAS, help="camera model")
    p.add_argument("--noise", type=float, nargs=2, metavar=("MISS", "FALSE"),
                   help="perception errors: probability a perceived relation is missed, and of a false contact per "
                        "camera frame")
    p.add_argument("--idle-stop", type=float, metavar="SECONDS",
                   help="end the episode as a deadlock once robot and worker have both been idle this long")
    p.add_argument("--max-attempts", type=int, default=DEFAULT_MAX_ATTEMPTS, metavar="N",
                   help="give up on a behaviour after N failures in a row at one goal: the episode ends as a skill "
                        f"failure (default {DEFAULT_MAX_ATTEMPTS}; panel task)")
    p.add_argument("--fault", action="append", type=_fault, metavar="KIND:DURING[:AFTER[:SECONDS]]",
                   help="inject a fault as in experiments (repeatable), e.g. suction_loss:install:1.0:0.5: the cup "
                        "lets go 1 s into install, for 0.5 s (panel task: suction_loss, blackout, unreachable; "
                        "window_installation: suction_loss)")
    p.add_argument("--log", default="out/run.jsonl", help="run log to write (default out/run.jsonl)")
    p.add_argument("--takeover", choices=("scripted", "interactive"),
                   help="when the executive is stuck, an operator takes the robot and hands it back once a learned "
                        "state matches again (panel task); the episode is saved as a correction recording")
    p.add_argument("--takeover-after", type=float, default=10.0, metavar="SECONDS",
                   help="simulated seconds the executive must be stuck before the takeover (default 10)")
    p.add_argument("--correction", metavar="FILE.jsonl",
                   help="correction recording to write when a takeover happened (default: beside the run log, "
                        "<log stem>.correction.jsonl)")
    p.add_argument("--context", type=float, default=5.0, metavar="SECONDS",
                   help="seconds of frames before the first takeover in the correction recording (default 5)")
    p.add_argument("--no-oracle", action="store_true",
                   help="do not decide on the ground truth beside the executive (docs/matching.md: the oracle; on "
                        "by default, it only observes)")
    p.add_argument("--picture", help="also draw the tree (PNG/SVG/DOT) with its final statuses")
    p.add_argument("--tree", action="store_true", help="print the tree with statuses at every decision change")
    p.add_argument("--gui", action="store_true", help="open the PyBullet GUI")
    p.add_argument("--quiet", action="store_true", help="no live progress line")
    p.set_defaults(func=handler("sim.taskplugin:run_main"))
    return p


def add_experiment(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``experiment``: a whole experiment config, locally or on a Ray cluster."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "experiment", help="run an experiment config (demonstrate, learn, evaluate) and write its results table",
        description="Record the config's demonstrations, learn their policies and run its evaluation sets, in "
                    "parallel; every finished job is appended to DIR/episodes.jsonl at once, and DIR/results.md "
                    "(.csv, .json, plots) is written at the end. See docs/experiments.md.")
    p.add_argument("config", help="experiment config (YAML), e.g. experiments/paper.yaml")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="folder for results, recordings, run logs")
    p.add_argument("--jobs", type=int, metavar="N", help="parallel jobs (default: the cores; with Ray: the cluster's)")
    p.add_argument("--resume", action="store_true", help="continue an experiment in DIR: run only what is missing")
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local process pool (default) or a Ray cluster (needs the [cluster] extra)")
    p.add_argument("--address", help="Ray cluster address to join (default: start a local Ray instance)")
    p.add_argument("--check", action="store_true", help="only check the config and print what it would run")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=handler("sim.experiment.cli:experiment_main"))
    return p


def add_tasks(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``tasks``: the installed task plugins."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "tasks", help="list the installed tasks (wrc.tasks plugins) and their shipped task files",
        description="List the installed task plugins (the wrc.tasks entry points): each one's name (the 'scene' of "
                    "its task files), what it is, its shipped task files (the values --task takes) and its shipped "
                    "policy folder. Example: wrc tasks")
    p.set_defaults(func=handler("sim.taskplugin:tasks_main"))
    return p
