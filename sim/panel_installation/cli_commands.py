"""The panel task's ``wrc record`` (reached through its plugin, ``sim.panel_installation.plugin``) and ``wrc snapshot``
(their options: ``sim.commands``, which registers and checks them). Every file is written through
:func:`executive.commands.output.writing`: beside its target, moved into place at the end."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.commands.output import writing
from executive.commands.viewer_options import viewing
from sim.bodylog import RecordingFeed
from sim.faults import FaultInjector
from sim.outcome import Outcome, Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import InteractiveOperator, ScriptedOperator, StatusLine
from sim.panel_installation.perception import Noise
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.run import check_strategy, pose_logger
from sim.panel_installation.worker import Subject

INTERRUPTED = 130
"""The exit status of a recording ended by Ctrl-C (``executive.cli.INTERRUPTED``)."""


def exit_status(outcome: Outcome) -> int:
    """``wrc record``'s exit status for a demonstration that ended with ``outcome``: 0 when the task was done, 130
    when Ctrl-C ended it, else 1 (a failure, or an operator who ended it: ``q``, the end of their input). The
    recording is written in every case."""
    if outcome.success:
        return 0
    if outcome.reason is Reason.INTERRUPTED and outcome.details.get("by") == "keyboard":
        return INTERRUPTED
    return 1


def record_main(args: argparse.Namespace) -> int:
    """``wrc record`` for the panel task (``sim.panel_installation.plugin``): record one demonstration; prints the
    outcome (standard output). Exit status: :func:`exit_status`."""
    noise = Noise(*args.noise) if args.noise else None
    strategy = check_strategy(args.strategy, args.task)
    with Episode(args.task, panels=args.panels, gui=args.gui, perception=args.camera, noise=noise) as episode:
        subject = Subject.draw(args.subject, args.seed, strategy)
        if args.plain:
            subject = subject.plain()
        episode.reset(subject, seed=args.seed)
        faults = list(args.fault or ())
        episode.faults = FaultInjector.of(faults)
        with viewing(args, name=f"wrc record: subject {args.subject}, seed {args.seed}") as viewer:
            feed = RecordingFeed(viewer, lambda write: pose_logger(episode, write, episode.task.perception_hz)) \
                if viewer is not None else None
            with writing(args.output, streamed=True) as path:
                writer = open_writer(path, episode, sink=feed, seed=args.seed,
                                     **({"faults": [f.describe() for f in faults]} if faults else {}))
                if args.interactive:
                    line = StatusLine(sys.stderr)
                    line.say(InteractiveOperator.HELP)
                    outcome = record_episode(
                        episode, writer, lambda e, on_call: InteractiveOperator(e, on_call, out=line),
                        observe=not args.no_observation, realtime=True, status=None if args.quiet else line)
                else:
                    outcome = record_episode(episode, writer, ScriptedOperator, observe=not args.no_observation)
    verdict = "success" if outcome.success else f"failure ({outcome.reason.value})"
    by = outcome.details.get("by")
    print(f"{args.output}: subject {subject.index} ({subject.strategy}), {episode.task.panels} panel(s), "
          f"seed {args.seed}: {verdict}" + (f" by {by}" if by else "") + f" at t={outcome.t:.2f} s")
    return exit_status(outcome)


def snapshot_main(args: argparse.Namespace) -> int:
    """Write the scene picture (and the camera view, or replay frames); says what it wrote on standard error."""
    from executive.recording import read_recording
    from sim.panel_installation import snapshot

    if args.replay:
        rec = read_recording(args.replay)
        info = rec.header.extra.get("subject", {})
        panels = int(rec.header.extra.get("panels", 1))
        seed = int(rec.header.extra.get("seed", info.get("seed", 0)))
        folder = Path(args.frames)
        with Episode(args.task, panels=panels) as episode:
            subject = Subject.draw(int(info.get("index", 0)), int(info.get("seed", seed)), info.get("strategy"))
            episode.reset(subject, seed=seed)
            operator = ScriptedOperator(episode)
            n, next_t = 0, 0.0
            while not episode.finished:
                if episode.time >= next_t:
                    with writing(folder / f"frame_{n:04d}.png") as path:
                        snapshot.write_png(path, snapshot.scene_image(episode, 320, 240),
                                           caption=snapshot.time_caption(episode.time))
                    n, next_t = n + 1, next_t + args.every
                operator.tick(episode.ground_truth())
                episode.step_physics(12)
        print(f"wrote {folder}: {n} frames", file=sys.stderr)
        return 0
    with Episode(args.task, panels=args.panels) as episode:
        episode.reset(Subject.draw(0, 0).plain(), seed=0)
        with writing(args.output) as path:
            snapshot.write_png(path, snapshot.scene_image(episode))
        print(f"wrote {args.output}", file=sys.stderr)
        if args.camera_view:
            with writing(args.camera_view) as path:
                snapshot.write_png(path, snapshot.camera_image(episode))
            print(f"wrote {args.camera_view}", file=sys.stderr)
    return 0
