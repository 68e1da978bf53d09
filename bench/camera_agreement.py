"""How often the ray-cast camera model agrees with the segmentation render, over an experiment's episodes.

    python bench/camera_agreement.py [experiments/paper.yaml] [-o FOLDER] [--jobs N] [--worst K] [--resume]
    python bench/camera_agreement.py -o FOLDER --report-only      # the figures of the jobs finished so far

Runs the experiment (its demonstrations and evaluation episodes, as ``wrc experiment`` does) with the segmentation
render driving every episode; at every camera frame the ray-cast model (``Perception.raycast_visible``) is also
evaluated on the same world state (it only reads the world, so the episode is the render's). One visibility
decision is one (frame, entity) pair: the entity in the world (parked nails are not) seen or not. The robot (it
always observes itself) and the panel on its cup (the force sensor reports it) are left out: the camera does not
decide them. Prints the agreement overall and per entity, the frames with the most disagreements, and the CPU
seconds both models took.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

_COUNTS: dict[str, Any] = {}


def _reset() -> None:
    _COUNTS.clear()
    _COUNTS.update(frames=0, decisions=collections.Counter(), agree=collections.Counter(),
                   seen_by={"segmentation": collections.Counter(), "raycast": collections.Counter()},
                   worst=[], cpu={"segmentation": 0.0, "raycast": 0.0})


def _install() -> None:
    """Wrap ``Perception.visible_entities`` (segmentation mode) so each call also scores the ray-cast model."""
    from sim.panel_installation.perception import Perception

    render = Perception.visible_entities

    def scored(self: Perception) -> set[str]:
        start = time.process_time()
        seen = render(self)
        middle = time.process_time()
        rays = self.raycast_visible()
        _COUNTS["cpu"]["segmentation"] += middle - start
        _COUNTS["cpu"]["raycast"] += time.process_time() - middle
        scene = self.scene
        parked = {f"nail_{i}" for i in range(len(scene.nail_ids))} - set(scene.nails.fired)
        robot: Any = self.robot
        held = scene.entity_of.get(robot.held_body) if robot.suction_holding() else None
        decided = set(scene.entity_of.values()) - parked - {"robot", held}
        frame = _COUNTS["frames"]
        _COUNTS["frames"] += 1
        wrong = []
        for entity in sorted(decided):
            _COUNTS["decisions"][entity] += 1
            if (entity in seen) == (entity in rays):
                _COUNTS["agree"][entity] += 1
            else:
                wrong.append(f"{entity}:{'segmentation' if entity in seen else 'raycast'}")
            for name, view in (("segmentation", seen), ("raycast", rays)):
                if entity in view:
                    _COUNTS["seen_by"][name][entity] += 1
        if wrong:
            _COUNTS["worst"].append([frame, round(scene.physics.time, 3), wrong])
        return seen

    Perception.visible_entities = scored  # type: ignore[method-assign]


def agreement_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """The experiment's job, with the camera agreement of its episode in the result's ``camera_agreement``."""
    from sim.experiment.jobs import run_job

    if not _COUNTS:
        _install()
    _reset()
    result = run_job(job)
    counts = dict(_COUNTS)
    counts["worst"] = sorted(counts["worst"], key=lambda w: -len(w[2]))[:20]
    result["camera_agreement"] = json.loads(json.dumps(counts))
    return result


def _entity_kind(entity: str) -> str:
    """Per-entity rows group panels and nails by kind (``panel_2`` -> ``panel_*``)."""
    head, _, tail = entity.rpartition("_")
    return f"{head}_*" if head and tail.isdigit() else entity


def report(records: list[dict[str, Any]], worst: int) -> None:
    """Print the agreement of the records' ``camera_agreement`` fields."""
    decisions: collections.Counter[str] = collections.Counter()
    agree: collections.Counter[str] = collections.Counter()
    seen: dict[str, collections.Counter[str]] = {"segmentation": collections.Counter(),
                                                 "raycast": collections.Counter()}
    cpu = {"segmentation": 0.0, "raycast": 0.0}
    frames, bad, episodes = 0, [], 0
    for record in records:
        counts = record.get("camera_agreement")
        if counts is None:
            continue
        episodes += 1
        frames += counts["frames"]
        for entity, n in counts["decisions"].items():
            decisions[_entity_kind(entity)] += n
            agree[_entity_kind(entity)] += counts["agree"].get(entity, 0)
        for name in seen:
            for entity, n in counts["seen_by"][name].items():
                seen[name][_entity_kind(entity)] += n
            cpu[name] += counts["cpu"][name]
        bad += [(len(w[2]), record.get("key", "?"), w[0], w[1], w[2]) for w in counts["worst"]]
    total, ok = sum(decisions.values()), sum(agree.values())
    if not total:
        print("no camera frames were scored")
        return
    print(f"{episodes} episode(s), {frames} camera frames, {total} (frame, entity) decisions: "
          f"{ok} agree = {100 * ok / total:.3f}%")
    print(f"  {'entity':10s} {'decisions':>9s} {'agree %':>8s} {'seen: render':>13s} {'raycast':>8s}")
    for entity in sorted(decisions):
        n = decisions[entity]
        print(f"  {entity:10s} {n:9d} {100 * agree[entity] / n:8.3f} {seen['segmentation'][entity]:13d} "
              f"{seen['raycast'][entity]:8d}")
    print(f"  CPU in the camera models: segmentation {cpu['segmentation']:.2f} s "
          f"({1000 * cpu['segmentation'] / max(frames, 1):.2f} ms/frame), raycast {cpu['raycast']:.2f} s "
          f"({1000 * cpu['raycast'] / max(frames, 1):.2f} ms/frame)")
    print(f"  worst frames (episode, frame, physics time, entity:the model that saw it):")
    for n, key, frame, t, wrong in sorted(bad, key=lambda b: (-b[0], b[1], b[2]))[:worst]:
        print(f"    {key} frame {frame} t={t:.2f}: {', '.join(wrong)}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default="experiments/paper.yaml")
    parser.add_argument("-o", "--output", default="/tmp/camera_agreement", help="the experiment's folder")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--wall-seconds", type=float, default=3600.0,
                        help="a job running longer is killed (a loaded machine needs more than the config's limit)")
    parser.add_argument("--worst", type=int, default=15, help="disagreeing frames to print")
    parser.add_argument("--report-only", action="store_true", help="print the figures of the folder's finished jobs")
    parser.add_argument("--resume", action="store_true", help="keep the folder's finished jobs, run the rest")
    args = parser.parse_args(argv)
    folder = Path(args.output)
    if not args.report_only:
        from sim.experiment.config import load_config
        from sim.experiment.engine import LocalEngine
        from sim.experiment.runner import Progress, Runner

        config = load_config(args.config)
        sys.path.insert(0, str(Path(__file__).resolve().parent))  # the workers import this module by name
        engine = LocalEngine(args.jobs, args.wall_seconds, target="camera_agreement:agreement_job")
        runner = Runner(config, folder, engine, resume=args.resume, progress=Progress(sys.stderr))
        try:
            runner.run()
        finally:
            engine.close()
            runner.close()
    records = [json.loads(line) for line in (folder / "episodes.jsonl").read_text(encoding="utf-8").splitlines()
               if line.strip()]
    report(records, args.worst)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
