"""The panel task's ``wrc record`` (reached through its plugin, ``sim.panel_installation.plugin``) and ``wrc snapshot``
(their options: ``sim.commands``, which registers them)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.faults import FaultInjector
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import InteractiveOperator, ScriptedOperator
from sim.panel_installation.perception import Noise
from sim.panel_installation.recorder import open_writer, record_episode
from sim.panel_installation.run import check_strategy
from sim.panel_installation.worker import Subject


def record_main(args: argparse.Namespace) -> int:
    """``wrc record`` for the panel task (``sim.panel_installation.plugin``): record one demonstration; prints the
    outcome. Exit code 0 when recorded (whatever the outcome)."""
    noise = Noise(*args.noise) if args.noise else None
    with Episode(args.task, panels=args.panels, gui=args.gui, perception=args.camera, noise=noise) as episode:
        subject = Subject.draw(args.subject, args.seed, check_strategy(args.strategy, args.task))
        if args.plain:
            subject = subject.plain()
        episode.reset(subject, seed=args.seed)
        faults = list(args.fault or ())
        episode.faults = FaultInjector.of(faults)
        writer = open_writer(args.output, episode, seed=args.seed,
                             **({"faults": [f.describe() for f in faults]} if faults else {}))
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
    from sim.panel_installation import snapshot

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
                    snapshot.write_png(folder / f"frame_{n:04d}.png", snapshot.scene_image(episode, 320, 240),
                                       caption=snapshot.time_caption(episode.time))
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

