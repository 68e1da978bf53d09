"""The simulator's ``wrc`` commands: ``record``, ``snapshot``, ``run``, ``experiment`` (``wrc.commands`` entry points).

Registration only, and light: building the ``wrc`` parser imports this module and nothing of PyBullet. Each command's
handler is imported when it runs (``sim.taskplugin`` for record, snapshot and run, which hand over to the ``--task``'s
plugin; ``sim.experiment.cli`` for experiment); without PyBullet they say so and exit 2.

The options every command shares (``--task``, ``--policy``, ``--guards``, ``--perception``, ``--log``, ``-o``,
``--seed``, ``--subject``, ``--quiet``) come from :mod:`executive.commands.options`; the simulator's own ones
(``--camera``, ``--panels``, ``--noise``, ``--strategy``, ``--plain``, ``--fault``, ``--gui``, ``--tick-hz``) are
defined here, once each. ``--camera`` is the camera model; ``--perception`` is the file of perceptible relations
(``record --perception MODE`` is the old spelling of ``record --camera MODE``: a deprecation warning).

Before a handler runs, :func:`validated` checks the options against the ``--task``: its task file loads, and an
option the task does not take (:data:`TASK_OPTIONS`, the task's ``TaskInfo.run_options``) is refused with a
one-line error, so nothing is silently ignored and nothing is written by a refused command.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from executive.attempts import DEFAULT_MAX_ATTEMPTS
from executive.commands import Handler, UsageError, handler, missing
from executive.commands.options import (Deprecated, add_guards, add_log, add_model, add_output, add_perception,
                                        add_policy, add_quiet, add_seed, add_subject, add_task, command,
                                        positive_float, positive_int)
from executive.commands.output import check_output, output_type
from executive.commands.viewer_options import add_viewer_options

CAMERAS = ("segmentation", "frustum", "raycast")
"""The camera models of ``sim.panel_installation.perception.Perception``."""
DEFAULT_TASK = "panel_installation"
"""The task of ``record``, ``snapshot`` and ``run`` without ``--task`` (``wrc tasks`` lists the installed ones)."""
DEFAULT_LOG = "out/run-{task}.jsonl"
"""``wrc run``'s run log without ``--log``: one per task, replaced by the next run of that task."""
DEFAULT_SCENE = "out/scene-{task}.png"
"""``wrc snapshot``'s picture without ``-o``: one per task, replaced by the next snapshot of that task."""

TASK_OPTIONS: dict[str, str] = {
    "policy": "--policy", "model": "--model", "agent_policy": "--agent-policy", "panels": "--panels",
    "subject": "--subject", "strategy": "--strategy", "plain": "--plain", "camera": "--camera", "noise": "--noise",
    "fault": "--fault", "idle_stop": "--idle-stop", "max_attempts": "--max-attempts", "takeover": "--takeover",
    "tick_hz": "--tick-hz", "tree": "--tree", "interactive": "--interactive", "no_observation": "--no-observation",
    "rerun": "--rerun", "rerun_connect": "--rerun-connect", "log_poses": "--log-poses",
}
"""The options of ``record`` and ``run`` that only some tasks take (argument name -> flag): a task takes those its
``TaskInfo.run_options`` names; any other given is refused. The rest every task takes."""
DEFAULTS: dict[str, Any] = {"subject": 0, "max_attempts": DEFAULT_MAX_ATTEMPTS}
"""The values of :data:`TASK_OPTIONS` left unset (None, so that a given one is told from the default)."""


def _fault(text: str) -> Any:
    """``--fault KIND:DURING[:AFTER[:SECONDS]]`` as a ``sim.faults.Fault`` (imported only when the option is given)."""
    from sim.faults import Fault

    try:
        return Fault.parse(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


# ------------------------------------------------------------------------------------------------ sim options


def add_strategy(p: argparse.ArgumentParser) -> None:
    p.add_argument("--strategy", metavar="NAME|PATH",
                   help="override the subject's strategy: a shipped name (panel_first, panel_and_gun, two_then_two) "
                        "or a strategy YAML (default: the subject's own)")


def add_plain(p: argparse.ArgumentParser) -> None:
    p.add_argument("--plain", action="store_true", help="a clean subject: no rollback, mistake or hesitation")


def add_panels(p: argparse.ArgumentParser) -> None:
    p.add_argument("--panels", type=positive_int, metavar="N",
                   help="number of panels, 1 to the task's slots (default: the task file's, 1 for panel_installation)")


def add_camera(p: argparse.ArgumentParser) -> None:
    p.add_argument("--camera", choices=CAMERAS, help="camera model (default: segmentation)")


def add_noise(p: argparse.ArgumentParser) -> None:
    p.add_argument("--noise", type=float, nargs=2, metavar=("MISS", "FALSE"),
                   help="perception errors: probability a perceived relation is missed, and of a false contact per "
                        "camera frame (default: none)")


def add_fault(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fault", action="append", type=_fault, metavar="KIND:DURING[:AFTER[:SECONDS]]",
                   help="inject a fault as in experiments (repeatable), e.g. suction_loss:position:2.0:0.5: the cup "
                        "lets go 2 s into position, for 0.5 s (panel task: suction_loss, blackout, unreachable; "
                        "window_installation: suction_loss)")


def add_gui(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gui", action="store_true", help="open the PyBullet GUI (needs a display)")


def _given(value: Any) -> bool:
    return value is not None and value is not False and value != []


def check_task_options(args: argparse.Namespace, command_name: str) -> Any:
    """Load the ``--task`` (its file checked) and refuse what it does not take: an option of :data:`TASK_OPTIONS`
    outside its ``TaskInfo.run_options``, a policy learned for another installed task. Fills the unset defaults.
    Returns the task's plugin."""
    from sim.taskplugin import plugin_for, plugins

    plugin = plugin_for(args.task)
    info = plugin.info(args.task)
    for dest, flag in TASK_OPTIONS.items():
        if _given(getattr(args, dest, None)) and dest not in info.run_options:
            takes = sorted(TASK_OPTIONS[d] for d in info.run_options if d in TASK_OPTIONS and hasattr(args, d))
            raise UsageError(f"{flag}: task {plugin.name!r} takes no {flag} in wrc {command_name} (it takes "
                             f"{', '.join(takes) or 'none of the task-specific options'})")
        if hasattr(args, dest) and getattr(args, dest) is None and dest in DEFAULTS:
            setattr(args, dest, DEFAULTS[dest])
    files = [("--policy", getattr(args, "policy", None))]
    files += [("--agent-policy", item.partition("=")[2]) for item in getattr(args, "agent_policy", None) or ()]
    installed = plugins()
    for flag, path in files:
        if not path:
            continue
        from executive.policy import load_policy

        tasks = {m.task for m in load_policy(path).models}
        other = sorted(t for t in tasks if t in installed and t != plugin.name)
        if other:
            raise UsageError(f"{flag} {path}: a policy of task {other[0]!r}, not of {plugin.name!r}; run it with "
                             f"--task {other[0]}")
    return plugin


def validated(check: Callable[[argparse.Namespace], None], run: Handler) -> Handler:
    """The handler ``run`` after ``check`` (which raises :class:`UsageError` for what it refuses): every option
    checked before anything is opened or written."""

    def checked(args: argparse.Namespace) -> int:
        try:
            check(args)
        except ImportError as err:
            raise missing(getattr(check, "__module__", __name__), err) from err
        return run(args)

    checked.__qualname__ = checked.__name__ = f"validated[{getattr(run, '__name__', 'handler')}]"
    return checked


def _check_record(args: argparse.Namespace) -> None:
    check_task_options(args, "record")


def _check_run(args: argparse.Namespace) -> None:
    plugin = check_task_options(args, "run")
    if args.log is None:
        args.log = DEFAULT_LOG.format(task=plugin.name)
    check_output(args.log, "--log", (".jsonl",))


def _check_snapshot(args: argparse.Namespace) -> None:
    from sim.taskplugin import plugin_for

    plugin = plugin_for(args.task)
    if args.output is None:
        args.output = DEFAULT_SCENE.format(task=plugin.name)
    check_output(args.output, "-o", (".png",))
    if args.replay is not None:
        from pathlib import Path

        if Path(args.frames).exists() and not Path(args.frames).is_dir():
            raise UsageError(f"--frames {args.frames}: is a file; expected a folder for the frames")
        check_output(Path(args.frames) / "frame_0000.png", "--frames", (".png",))
        if not Path(args.replay).is_file():
            raise UsageError(f"--replay {args.replay}: no such recording")


# ------------------------------------------------------------------------------------------------ commands


def add_record(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``record``: a simulated demonstration."""
    rec = command(subparsers, "record", help="record a simulated demonstration (wrc-demo/1 JSON Lines)",
                  example="wrc record --subject 0 --seed 1 --plain -o out/demo.jsonl")
    add_task(rec, DEFAULT_TASK)
    add_subject(rec)
    rec.set_defaults(subject=None)
    add_strategy(rec)
    add_panels(rec)
    add_seed(rec)
    add_output(rec, "recording", (".jsonl",))
    add_viewer_options(rec, log=False)
    rec.add_argument("--interactive", action="store_true",
                     help="you are the operator: type g (grasp), p (position), r (release), b (reposition), "
                          "q (quit), each then Enter; the status line says which keys make sense")
    add_gui(rec)
    rec.add_argument("--no-observation", action="store_true", help="do not record the robot's observations")
    add_camera(rec)
    rec.add_argument("--perception", dest="camera", choices=CAMERAS, action=Deprecated, instead="--camera",
                     help=argparse.SUPPRESS)
    add_noise(rec)
    add_plain(rec)
    add_fault(rec)
    add_quiet(rec)
    rec.set_defaults(func=validated(_check_record, handler("sim.taskplugin:record_main")))
    return rec


def add_snapshot(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``snapshot``: pictures of the scene and the camera's view."""
    snap = command(subparsers, "snapshot", help="render the scene and the robot camera's view to PNG",
                   example="wrc snapshot -o out/scene.png --camera-view out/camera.png")
    add_output(snap, "scene picture", (".png",), required=False,
               default=DEFAULT_SCENE.format(task="TASK"))
    snap.set_defaults(output=None)
    snap.add_argument("--camera-view", metavar="FILE", type=output_type("--camera-view", (".png",)),
                      help="also write the robot camera's view (.png)")
    add_panels(snap)
    add_task(snap, DEFAULT_TASK)
    snap.add_argument("--replay", metavar="RECORDING",
                      help="re-run a recording (its subject and seed) and write PNG frames")
    snap.add_argument("--frames", default="frames", metavar="DIR",
                      help="folder for --replay frames (default frames; frame_NNNN.png in it are replaced)")
    snap.add_argument("--every", type=positive_float, default=2.0, metavar="SECONDS",
                      help="seconds of sim time between --replay frames, > 0 (default 2.0)")
    snap.set_defaults(func=validated(_check_snapshot, handler("sim.taskplugin:snapshot_main")))
    return snap


def add_run(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``run``: the executive against the simulated world."""
    p = command(subparsers, "run", help="run the executive against the simulated world (headless by default)",
                example="wrc run --policy out/policy.yaml --subject 3 --seed 7 --panels 4",
                description="Run the executive against the simulated world (headless by default). Exit status 0 "
                            "when the task succeeded, 1 when it did not, 2 on bad input, 130 on Ctrl-C.")
    add_task(p, DEFAULT_TASK)
    p.add_argument("--agent-policy", action="append", metavar="AGENT=FILE",
                   help="with a task of several robots (window_installation): the policy of one of them (default: "
                        "the shipped ones)")
    add_policy(p)
    add_guards(p)
    add_perception(p)
    add_model(p)
    add_panels(p)
    add_subject(p)
    p.set_defaults(subject=None)
    add_strategy(p)
    add_plain(p)
    add_seed(p)
    p.add_argument("--tick-hz", type=positive_float, metavar="HZ",
                   help="tree tick rate, > 0 (default: the task's: 30 for panel_installation, 10 for "
                        "window_installation)")
    add_camera(p)
    add_noise(p)
    p.add_argument("--idle-stop", type=positive_float, metavar="SECONDS",
                   help="end the episode as a deadlock once robot and worker have both been idle this long, > 0 "
                        "(default: never)")
    p.add_argument("--max-attempts", type=positive_int, metavar="N",
                   help="give up on a behaviour after N failures in a row at one goal: the episode ends as a skill "
                        f"failure (default {DEFAULT_MAX_ATTEMPTS}; panel task)")
    add_fault(p)
    add_log(p, write=True, default=DEFAULT_LOG.format(task="TASK"))
    p.set_defaults(log=None)
    p.add_argument("--mcap", metavar="FILE.mcap", type=output_type("--mcap", (".mcap",)),
                   help="after the run, also write its run log as MCAP typed for ROS 2, for Foxglove (wrc "
                        "export-run; needs the [viz] extra)")
    p.add_argument("--takeover", choices=("scripted", "interactive"),
                   help="when the executive is stuck, an operator takes the robot and hands it back once a learned "
                        "state matches again (panel task); the episode is saved as a correction recording")
    p.add_argument("--takeover-after", type=positive_float, default=10.0, metavar="SECONDS",
                   help="simulated seconds the executive must be stuck before the takeover (default 10)")
    p.add_argument("--correction", metavar="FILE", type=output_type("--correction", (".jsonl",)),
                   help="correction recording to write when a takeover happened (default: beside the run log, "
                        "<log stem>.correction.jsonl)")
    p.add_argument("--context", type=float, default=5.0, metavar="SECONDS",
                   help="seconds of frames before the first takeover in the correction recording (default 5)")
    p.add_argument("--no-oracle", action="store_true",
                   help="do not decide on the ground truth beside the executive (docs/matching.md: the oracle; on "
                        "by default, it only observes)")
    p.add_argument("--picture", metavar="FILE", type=output_type("--picture", (".png", ".svg", ".dot")),
                   help="also draw the tree (.png, .svg, .dot) with its final statuses")
    p.add_argument("--tree", action="store_true", help="print the tree with statuses at every decision change")
    add_gui(p)
    add_quiet(p)
    add_viewer_options(p)
    p.set_defaults(func=validated(_check_run, handler("sim.taskplugin:run_main")))
    return p


def add_experiment(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``experiment``: a whole experiment config, locally or on a Ray cluster."""
    p = command(subparsers, "experiment",
                help="run an experiment config (demonstrate, learn, evaluate) and write its results table",
                example="wrc experiment experiments/smoke.yaml -o out/smoke",
                description="Record the config's demonstrations, learn their policies and run its evaluation sets, "
                            "in parallel; every finished job is appended to DIR/episodes.jsonl at once, and "
                            "DIR/results.md (.csv, .json, plots) is written at the end. See docs/experiments.md.")
    p.add_argument("config", help="experiment config (YAML), e.g. experiments/paper.yaml")
    p.add_argument("-o", "--output", required=True, metavar="DIR", type=_output_folder,
                   help="folder for results, recordings, run logs (made when missing)")
    p.add_argument("--jobs", type=positive_int, metavar="N",
                   help="parallel jobs (default: the cores; with Ray: the cluster's)")
    p.add_argument("--resume", action="store_true", help="continue an experiment in DIR: run only what is missing")
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local process pool (default) or a Ray cluster (needs the [cluster] extra)")
    p.add_argument("--address", help="Ray cluster address to join (default: start a local Ray instance)")
    p.add_argument("--check", action="store_true", help="only check the config and print what it would run")
    add_quiet(p)
    p.set_defaults(func=handler("sim.experiment.cli:experiment_main"))
    return p


def _output_folder(text: str) -> str:
    """An argparse ``type``: a folder to write into, existing or one ``executive.commands.output`` may create."""
    from pathlib import Path

    from executive.commands.output import CREATE_RULE, creatable

    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a file; expected a folder")
    if not folder.exists() and not creatable(folder) and not folder.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: no folder {folder.parent}; {CREATE_RULE}")
    return text


def add_tasks(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``tasks``: the installed task plugins."""
    p = command(subparsers, "tasks", help="list the installed tasks (wrc.tasks plugins) and their shipped task files",
                example="wrc tasks",
                description="List the installed task plugins (the wrc.tasks entry points): each one's name (the "
                            "'scene' of its task files), what it is, its shipped task files (the values --task "
                            "takes) and its shipped policy folder.")
    p.set_defaults(func=handler("sim.taskplugin:tasks_main"))
    return p
