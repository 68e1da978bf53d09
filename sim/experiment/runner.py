"""Running an experiment: demonstrations, then policies, then evaluation episodes, with nothing lost.

Every finished job is appended at once to ``DIR/episodes.jsonl`` (one JSON object a line, flushed and synced), so
a killed run (Ctrl-C, ``kill -9``, a crashed worker) loses at most the jobs that were running. ``resume`` reads
that file and runs only what is missing; since every seed comes from the config, a resumed experiment ends with the
same table as an uninterrupted one. The order of work:

1. record every demonstration (a job each: the scripted operator drives the robot beside the subject; the
   recording is learned into a policy at once) — ``DIR/demos/ID.jsonl``, ``DIR/policies/ID.yaml``;
2. learn the merged policies (from several recordings) in this process;
3. evaluation sets whose policies are known: one job per episode; an episode with ``attempts > 1`` is tried
   again (seed + 1000 k) until one attempt succeeds;
4. once every demonstrator episode is in, choose the representative policy (``representative`` in the config)
   and run the sets that use it;
5. the correction rounds, one after the other (``corrections:`` in the config; ``sim.experiment.corrections``).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from sim.experiment.config import ATTEMPT_SEED_STEP, Config, EvalSet
from sim.experiment.engine import Engine

RESULTS = "episodes.jsonl"


class ExperimentError(ValueError):
    """An experiment folder that cannot be used as asked (names the file and what to do)."""


# ------------------------------------------------------------------------------------------------ the results file


class ResultsFile:
    """``DIR/episodes.jsonl``: the records of every finished job of one config."""

    def __init__(self, folder: Path, config: Config, *, resume: bool) -> None:
        self.path = folder / RESULTS
        self.config_hash = config.hash
        self.records: dict[str, dict[str, Any]] = {}
        self.warnings: list[str] = []
        if self.path.exists() and self.path.stat().st_size > 0:
            if not resume:
                raise ExperimentError(f"{self.path} already holds results: pass --resume to continue that "
                                      "experiment, or choose another -o folder")
            self._read()
        folder.mkdir(parents=True, exist_ok=True)
        self._handle = open(self.path, "a", encoding="utf-8")
        if self.path.stat().st_size and not self._ends_with_newline():
            self._handle.write("\n")  # a line cut by a kill: leave it, start the next record on a line of its own

    def _ends_with_newline(self) -> bool:
        with open(self.path, "rb") as handle:
            handle.seek(-1, os.SEEK_END)
            return handle.read(1) == b"\n"

    def _read(self) -> None:
        with open(self.path, encoding="utf-8", errors="replace") as handle:
            for number, line in enumerate(handle, 1):
                if not line.strip():
                    continue
                try:
                    record = json.loads(line)
                except ValueError:
                    self.warnings.append(f"{self.path}:{number}: not a complete JSON record (cut by a kill?); "
                                         "that job runs again")
                    continue
                if not isinstance(record, dict) or "key" not in record:
                    self.warnings.append(f"{self.path}:{number}: not an experiment record; ignored")
                    continue
                if record.get("config_hash") != self.config_hash:
                    raise ExperimentError(
                        f"{self.path}:{number}: written by another config (hash {record.get('config_hash')}, this "
                        f"one is {self.config_hash}: the config or a file it names changed); use a new -o folder")
                self.records[record["key"]] = record

    def add(self, record: dict[str, Any]) -> None:
        record = {"config_hash": self.config_hash, **record}
        self._handle.write(json.dumps(record, separators=(",", ":"), default=str) + "\n")
        self._handle.flush()
        os.fsync(self._handle.fileno())
        self.records[record["key"]] = record

    def close(self) -> None:
        self._handle.close()

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [r for r in self.records.values() if r.get("kind") == kind]


# ------------------------------------------------------------------------------------------------ progress


class Progress:
    """A live bar on a terminal (tqdm), plain lines every ``every`` seconds otherwise."""

    def __init__(self, stream: TextIO | None, every: float = 15.0) -> None:
        self.stream = stream
        self.total = 0
        self.done = 0
        self.ok = 0
        self.start = time.monotonic()
        self._last = 0.0
        self.every = every
        self._bar: Any = None
        if stream is not None and getattr(stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self._bar = tqdm(total=0, file=stream, unit="job", dynamic_ncols=True)

    def add(self, n: int) -> None:
        self.total += n
        if self._bar is not None:
            self._bar.total = self.total
            self._bar.refresh()

    def finished(self, success: bool) -> None:
        self.done += 1
        self.ok += int(success)
        elapsed = max(1e-9, time.monotonic() - self.start)
        rate = self.done / elapsed * 60
        if self._bar is not None:
            self._bar.update(1)
            self._bar.set_postfix_str(f"{self.ok} ok, {rate:.1f}/min")
        elif self.stream is not None and (time.monotonic() - self._last >= self.every or self.done == self.total):
            self._last = time.monotonic()
            eta = (self.total - self.done) / (self.done / elapsed) if self.done else float("nan")
            print(f"[{self.done}/{self.total}] {self.ok} succeeded, {rate:.1f} jobs/min, "
                  f"ETA {eta / 60:.1f} min", file=self.stream, flush=True)

    def write(self, text: str) -> None:
        if self.stream is None:
            return
        if self._bar is not None:
            self._bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


# ------------------------------------------------------------------------------------------------ planning


def _slug(text: str | None) -> str:
    return "own" if text is None else Path(text).stem


@dataclass
class Group:
    """The attempts of one evaluation episode: same set, policy, subject, seed and strategy."""

    set: EvalSet
    policy: str
    subject: int
    seed: int
    strategy: str | None
    demo: str | None = None

    def key(self, attempt: int) -> str:
        return f"{self.set.name}/{self.policy}/s{self.subject}/seed{self.seed}/{_slug(self.strategy)}/a{attempt}"


def groups_of(ev: EvalSet, policies: list[str], config: Config) -> list[Group]:
    """The episodes of an evaluation set for the given policies (first attempts; retries come on failure)."""
    out: list[Group] = []
    for policy in policies:
        if ev.subjects is None:
            demo = config.demo(policy)
            subjects: list[tuple[int, list[int]]] = [(demo.subject, [demo.seed + int(ev.seed_offset or 0)])]
            default_strategy = demo.strategy
        else:
            default_strategy = None
            subjects = []
            for i, s in enumerate(ev.subjects):
                seeds = list(ev.seeds) if ev.seeds is not None else [int(ev.seed_start or 0) + i]
                subjects.append((s, seeds))
        for subject, seeds in subjects:
            for seed in seeds:
                for strategy in ev.strategies:
                    out.append(Group(ev, policy, subject, seed, strategy or default_strategy,
                                     policy if ev.subjects is None else None))
    return out


@dataclass
class Runner:
    """Runs one config into one folder on one engine."""

    config: Config
    folder: Path
    engine: Engine
    resume: bool = False
    progress: Progress = field(default_factory=lambda: Progress(None))
    results: ResultsFile = field(init=False)
    policy_text: dict[str, str] = field(default_factory=dict)
    _queue: list[tuple[dict[str, Any], Callable[[dict[str, Any], dict[str, Any]], None]]] = field(default_factory=list)
    _callbacks: dict[str, Callable[[dict[str, Any], dict[str, Any]], None]] = field(default_factory=dict)
    jobs_run: int = 0

    def __post_init__(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self.results = ResultsFile(self.folder, self.config, resume=self.resume)
        for warning in self.results.warnings:
            self.progress.write(f"warning: {warning}")

    # -- the job loop ----------------------------------------------------------------------------------------------
    def _enqueue(self, job: dict[str, Any], done: Callable[[dict[str, Any], dict[str, Any]], None]) -> None:
        self._queue.append((job, done))
        self.progress.add(1)

    def _drain(self) -> None:
        """Run queued jobs (and those their callbacks queue) until none is left."""
        while self._queue or self.engine.running():
            while self._queue and self.engine.running() < self.engine.capacity:
                job, done = self._queue.pop(0)
                self._callbacks[job["key"]] = done
                self.engine.submit(job)
            for job, result in self.engine.wait():
                self.jobs_run += 1
                self._callbacks.pop(job["key"])(job, result)
                self.progress.finished(bool(result.get("success")))

    # -- stage 1: demonstrations -----------------------------------------------------------------------------------
    def _paths(self, demo_id: str) -> tuple[Path, Path]:
        return self.folder / "demos" / f"{demo_id}.jsonl", self.folder / "policies" / f"{demo_id}.yaml"

    def _demonstrations(self) -> None:
        for demo in self.config.demonstrations:
            recording, policy = self._paths(demo.id)
            key = f"demo/{demo.id}"
            if key in self.results.records and policy.is_file():
                self.policy_text[demo.id] = policy.read_text(encoding="utf-8")
                continue
            job = {"kind": "record", "key": key, "id": demo.id, "task": self.config.task, "scene": self.config.scene,
                   "subject": demo.subject,
                   "seed": demo.seed, "strategy": demo.strategy, "plain": demo.plain, "panels": demo.panels,
                   "camera": demo.camera, "noise": vars(demo.noise), "overrides": dict(demo.overrides),
                   "recording": str(recording), "idle_stop": self.config.idle_stop,
                   **({"faults": [dict(f) for f in demo.faults]} if demo.faults else {})}
            self._enqueue(job, self._demo_done)
        self._drain()

    def _demo_done(self, job: dict[str, Any], result: dict[str, Any]) -> None:
        demo_id = job["id"]
        _, policy = self._paths(demo_id)
        text = result.pop("policy_text", None)
        if text is not None:
            atomic_write_text(policy, text)
            self.policy_text[demo_id] = text
            result["policy"] = str(policy)
        self.results.add({"kind": "demonstration", "key": job["key"], "id": demo_id, "subject": job["subject"],
                          "seed": job["seed"], "recording": job["recording"], **result})
        if text is None:
            self.progress.write(f"demonstration {demo_id}: {result.get('class')}: {result.get('why', '')}")

    # -- stage 2: merged policies ----------------------------------------------------------------------------------
    def _merged(self) -> None:
        from executive.learning import learn
        from executive.policy import dump_policy, save_policy
        from skills.registry import SkillRegistry

        for name, members in self.config.merged.items():
            # A demonstration that did not complete the task does not demonstrate it: merged policies learn from
            # the ones that did (a single-demonstration policy of a failed one is kept: it is counted infeasible).
            done = [m for m in members if self.results.records.get(f"demo/{m}", {}).get("demo_success")]
            left_out = [m for m in members if m not in done]
            if left_out:
                self.progress.write(f"merged policy {name}: {len(done)} of {len(members)} demonstrations; left out "
                                    f"(task not completed): {', '.join(left_out)}")
            paths = self.merged_recordings(name)
            if not paths:
                continue
            policy, _ = learn(paths, skills=SkillRegistry())
            target = self.folder / "policies" / f"{name}.yaml"
            save_policy(policy, target)
            self.policy_text[name] = dump_policy(policy)
        for name, path in self.config.files.items():
            if isinstance(path, str):
                self.policy_text[name] = Path(path).read_text(encoding="utf-8")
            else:  # one policy per robot: the texts travel together, as JSON
                self.policy_text[name] = json.dumps({agent: Path(p).read_text(encoding="utf-8")
                                                     for agent, p in path.items()}, sort_keys=True)

    def merged_recordings(self, name: str) -> list[Path]:
        """The recordings merged policy ``name`` is learned from: its demonstrations that completed the task."""
        return [self._paths(m)[0] for m in self.config.merged[name]
                if self.results.records.get(f"demo/{m}", {}).get("demo_success") and self._paths(m)[0].is_file()]

    # -- stage 3/4: evaluations ------------------------------------------------------------------------------------
    def _policies_of(self, ev: EvalSet, representative: str | None) -> list[str]:
        if ev.policies == "each":
            ids = [d.id for d in self.config.demonstrations]
        elif ev.policies == "all":
            ids = self.config.policy_ids()
        elif ev.policies == "representative":
            ids = [representative] if representative else []
        else:
            ids = list(ev.policies)
        return [p for p in ids if p in self.policy_text]

    def _episode_job(self, group: Group, attempt: int) -> dict[str, Any]:
        ev, cfg = group.set, self.config
        seed = group.seed + ATTEMPT_SEED_STEP * attempt
        key = group.key(attempt)
        overrides = {**dict(ev.overrides), **dict(ev.intruder or {})}
        return {"kind": "episode", "key": key, "id": key, "set": ev.name, "policy": group.policy,
                "policy_text": self.policy_text[group.policy], "subject": group.subject, "seed": seed,
                "base_seed": group.seed, "attempt": attempt, "strategy": group.strategy, "plain": ev.plain,
                "overrides": overrides, "panels": ev.panels, "camera": ev.camera, "noise": vars(ev.noise),
                "faults": [dict(f) for f in ev.faults],
                "tick_hz": ev.tick_hz, "task": cfg.task, "scene": cfg.scene, "guards": _guards(cfg),
                "perception": _perception(cfg),
                "idle_stop": cfg.idle_stop, "keep_runlogs": cfg.keep_runlogs,
                **({"robot": dict(ev.robot)} if ev.robot else {}),
                "runlog": str(self.folder / "runs" / f"{key.replace('/', '__')}.jsonl")}

    def _schedule(self, group: Group) -> None:
        """Queue the next attempt of ``group`` that is not in the results yet (none if it is decided)."""
        for attempt in range(group.set.attempts):
            record = self.results.records.get(group.key(attempt))
            if record is None:
                self._enqueue(self._episode_job(group, attempt), lambda j, r, g=group: self._episode_done(g, j, r))
                return
            if record.get("success") or record.get("class") == "policy_error":
                return

    def _episode_done(self, group: Group, job: dict[str, Any], result: dict[str, Any]) -> None:
        record = {k: v for k, v in job.items() if k not in ("policy_text", "kind", "id", "keep_runlogs")}
        self.results.add({"kind": "episode", **record, "demo": group.demo, **result})
        if not result.get("success") and result.get("class") != "policy_error":
            self._schedule(group)  # another attempt (a policy that does not compile fails the same way each time)

    def representative(self) -> str | None:
        """The representative policy, from the demonstrator episodes (``representative`` in the config)."""
        choice = self.config.representative
        if choice not in ("first_feasible", "most_successful"):
            return choice if choice in self.policy_text else None
        demo_sets = {e.name for e in self.config.evaluations if e.subjects is None}
        wins: dict[str, int] = {}
        for r in self.results.of_kind("episode"):
            if r.get("set") in demo_sets:
                wins[r["policy"]] = wins.get(r["policy"], 0) + int(bool(r.get("success")))
        order = [d.id for d in self.config.demonstrations if d.id in self.policy_text]
        feasible = [p for p in order if wins.get(p, 0) > 0]
        if not feasible:
            return None
        if choice == "first_feasible":
            return feasible[0]
        return max(feasible, key=lambda p: (wins[p], -order.index(p)))

    def run(self) -> str | None:
        """Run everything that is missing; returns the representative policy (None if there is none)."""
        self._demonstrations()
        self._merged()
        later = [e for e in self.config.evaluations if e.policies == "representative"]
        for ev in self.config.evaluations:
            if ev not in later:
                for group in groups_of(ev, self._policies_of(ev, None), self.config):
                    self._schedule(group)
        self._drain()
        representative = self.representative()
        for ev in later:
            for group in groups_of(ev, self._policies_of(ev, representative), self.config):
                self._schedule(group)
        self._drain()
        if self.config.corrections is not None:
            from sim.experiment.corrections import CorrectionLoop

            CorrectionLoop(self).run()
        return representative

    def close(self) -> None:
        self.results.close()
        self.progress.close()


def _guards(config: Config) -> str | None:
    if config.guards == "none":
        return None
    if config.guards in (None, "shipped"):
        from sim.taskplugin import plugin

        return str(plugin(config.scene).shipped("guards.yaml"))
    return config.guards


def _perception(config: Config) -> str | None:
    if config.perception in (None, "shipped"):
        return None
    return config.perception


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (a reader never sees half a file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)
