"""The ``wrc record`` and ``wrc snapshot`` sub-commands (wired into ``executive.cli`` by :func:`add_parsers`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from sim.episode import Episode
from sim.operator import InteractiveOperator, ScriptedOperator
from sim.perception import Noise
from sim.recorder import open_writer, record_episode
from sim.run import check_strategy
from sim.worker import Subject


def add_parsers(subparsers: Any) -> None:
    """Add ``record`` and ``snapshot`` to an argparse sub-parser set."""
    rec = subparsers.add_parser("record", help="record a simulated demonstration (wrc-demo/1 JSON Lines)")
    rec.add_argument("--subject", type=int, default=0, help="subject index (its human variety is drawn from it)")
    rec.add_argument("--strategy", metavar="NAME|PATH",
                     help="override the subject's strategy: a shipped name (panel_first, panel_and_gun, "
                          "two_then_two) or a strategy YAML")
    rec.add_argument("--panels", type=int, help="number of panels (1..4; default: the task's)")
    rec.add_argument("--seed", type=int, default=0, help="seed of the episode's randomness")
    rec.add_argument("--task", default="panels", help="task name or YAML path")
    rec.add_argument("-o", "--output", required=True, help="recording to write (.jsonl)")
    rec.add_argument("--interactive", action="store_true",
                     help="you are the operator: type g (grasp), p (position), r (release), b (reposition), q + Enter")
    rec.add_argument("--gui", action="store_true", help="open the PyBullet GUI")
    rec.add_argument("--no-observation", action="store_true", help="do not record the robot's observations")
    rec.add_argument("--perception", choices=("segmentation", "frustum"), help="camera model")
    rec.add_argument("--noise", type=float, nargs=2, metavar=("MISS", "FALSE"), help="perception error rates")
    rec.add_argument("--plain", action="store_true", help="a clean subject: no rollback, mistake or hesitation")
    rec.set_defaults(func=record_main)
    snap = subparsers.add_parser("snapshot", help="render the scene and the robot camera's view to PNG")
    snap.add_argument("-o", "--output", default="scene.png", help="scene picture (PNG)")
    snap.add_argument("--camera-view", help="also write the robot camera's view (PNG)")
    snap.add_argument("--panels", type=int, help="number of panels")
    snap.add_argument("--task", default="panels", help="task name or YAML path")
    snap.add_argument("--replay", help="re-run a recording (its subject and seed) and write PNG frames")
    snap.add_argument("--frames", default="frames", help="folder for --replay frames")
    snap.add_argument("--every", type=float, default=2.0, help="seconds of sim time between --replay frames")
    snap.set_defaults(func=snapshot_main)


def record_main(args: argparse.Namespace) -> int:
    """Record one demonstration; prints the outcome. Exit code 0 when recorded (whatever the outcome)."""
    noise = Noise(*args.noise) if args.noise else None
    with Episode(args.task, panels=args.panels, gui=args.gui, perception=args.perception, noise=noise) as episode:
        subject = Subject.draw(args.subject, args.seed, check_strategy(args.strategy, args.task))
        if args.plain:
            subject = subject.plain()
        episode.reset(subject, seed=args.seed)
        writer = open_writer(args.output, episode, seed=args.seed)
        if args.interactive:
            print("operator keys: g grasp, p position, r release, b reposition, q quit (then Enter)")
            outcome = record_episode(episode, writer, InteractiveOperator, observe=not args.no_observation,
                                     realtime=True, status=sys.stdout)
        else:
            outcome = record_episode(episode, writer, ScriptedOperator, observe=not args.no_observation)
    verdict = "success" if outcome.success else f"failure ({outcome.reason.value})"
    print(f"{args.output}: subject {subject.index} ({subject.strategy}), {episode.task.panels} panel(s), "
          f"seed {args.seed}: {verdict} at t={outcome.t:.2f} s")
    return 0


def snapshot_main(args: argparse.Namespace) -> int:
    """Write the scene picture (and the camera view, or replay frames)."""
    from executive.recording import read_recording
    from sim import snapshot

    if args.replay:
        rec = read_recording(args.replay)
        info = rec.header.extra.get("subject", {})
        panels = int(rec.header.extra.get("panels", 1))
        seed = int(rec.header.extra.get("seed", info.get("seed", 0)))
        folder = Path(args.frames)
        folder.mkdir(parents=True, exist_ok=True)
        with Episode(args.task, panels=panels) as episode:
            subject = Subject.draw(int(info.get("index", 0)), int(info.get("seed", seed)), info.get("strategy"))
            episode.reset(subject, seed=seed)
            operator = ScriptedOperator(episode)
            n, next_t = 0, 0.0
            while not episode.finished:
                if episode.time >= next_t:
                    snapshot.write_png(folder / f"frame_{n:04d}.png", snapshot.scene_image(episode, 320, 240))
                    n, next_t = n + 1, next_t + args.every
                operator.tick(episode.ground_truth())
                episode.step_physics(12)
        print(f"{folder}: {n} frames")
        return 0
    with Episode(args.task, panels=args.panels) as episode:
        episode.reset(Subject.draw(0, 0).plain(), seed=0)
        print(snapshot.write_png(args.output, snapshot.scene_image(episode)))
        if args.camera_view:
            print(snapshot.write_png(args.camera_view, snapshot.camera_image(episode)))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (``python -m sim.cli_commands record ...``) until ``wrc`` wires these in."""
    parser = argparse.ArgumentParser(prog="wrc")
    add_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
