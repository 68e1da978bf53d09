"""The wall-panel installation task as a plugin (``sim.taskplugin``): a mobile manipulator with a suction cup holds
panels at the wall while a simulated worker nails them (``sim/panel_installation/panel_installation.yaml``; the world:
``sim.panel_installation.episode``; the shipped policy: ``policies/panel_installation/``).

Its experiment jobs: a demonstration by the scripted operator, learned at once (:func:`record_job`), and one episode
under the executive (:func:`episode_job`). Heavy imports happen inside the functions: ``wrc tasks`` loads this module
without PyBullet.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.taskplugin import TaskInfo, TaskPlugin

EVALUATION_KEYS = frozenset({"strategy", "plain", "panels", "camera", "noise", "intruder", "faults", "overrides",
                             "robot"})
"""The evaluation-set keys of this task: its worker (strategy, plain, overrides, intruder), panels, camera, faults
and the robot override."""
RUN_OPTIONS = frozenset({"policy", "model", "panels", "subject", "strategy", "plain", "camera", "noise", "fault",
                         "idle_stop", "max_attempts", "takeover", "tick_hz", "tree", "interactive",
                         "no_observation", "rerun", "rerun_connect", "log_poses"})
"""The task-specific options of ``wrc record`` and ``wrc run`` this task takes (``sim.commands.TASK_OPTIONS``)."""


class PanelInstallation(TaskPlugin):
    """The wall-panel installation task."""

    name = "panel_installation"
    description = "a mobile manipulator holds wall panels on a suction cup while a simulated worker nails them"
    task_package = "sim.panel_installation"
    task_folder = ""
    renamed_from = ("panels", "wall_panels")
    handlers = {"record_main": "sim.panel_installation.cli_commands:record_main",
                "snapshot_main": "sim.panel_installation.cli_commands:snapshot_main",
                "run_main": "sim.panel_installation.run:run_main",
                "record_job": "sim.panel_installation.plugin:record_job",
                "episode_job": "sim.panel_installation.plugin:episode_job"}

    def info(self, task: str | Path) -> TaskInfo:
        from sim.experiment.results import PAPER
        from sim.panel_installation.task import load_task

        loaded = load_task(task)
        return TaskInfo(tick_hz=30.0, demonstrations=True, subjects=True, evaluation_keys=EVALUATION_KEYS,
                        robot_override=True, robot=loaded.robot, check_strategy=_check_strategy,
                        check_overrides=_check_overrides, reference=PAPER, takeover=True,
                        run_options=RUN_OPTIONS)

    def shipped_policies(self, task: str | Path) -> str:
        return str(self.shipped("policy.yaml"))


def _check_strategy(name_or_path: str) -> None:
    """Load a worker strategy; raises ``ValueError`` naming every problem of it."""
    from sim.panel_installation.strategy import load_strategy

    load_strategy(name_or_path)


def _check_overrides(overrides: Mapping[str, Any]) -> None:
    """Raises ``TypeError``/``ValueError`` when ``overrides`` are not parameters of a worker subject."""
    from sim.panel_installation.subject import Subject

    Subject.draw(0, 0).with_overrides(**dict(overrides))


def _subject(job: Mapping[str, Any]) -> Any:
    from sim.panel_installation.worker import Subject

    subject = Subject.draw(int(job["subject"]), int(job["seed"]), job.get("strategy"))
    if job.get("plain"):
        subject = subject.plain()
    overrides = dict(job.get("overrides") or {})
    if overrides:
        subject = subject.with_overrides(**overrides)
    return subject


def _noise(job: Mapping[str, Any]) -> Any:
    from sim.panel_installation.perception import Noise

    noise = job.get("noise") or {}
    return Noise(float(noise.get("miss", 0.0)), float(noise.get("false", 0.0))) if noise else None


def record_job(job: Mapping[str, Any]) -> dict[str, Any]:
    from executive.learning import learn
    from executive.policy import dump_policy
    from sim.faults import FaultInjector
    from sim.panel_installation.episode import Episode
    from sim.panel_installation.operator import ScriptedOperator
    from sim.panel_installation.recorder import open_writer, record_episode
    from skills.registry import SkillRegistry

    path = Path(job["recording"])
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".partial")
    subject = _subject(job)
    with Episode(job["task"], panels=int(job["panels"]), perception=job.get("camera"),
                 noise=_noise(job)) as episode:
        episode.reset(subject, seed=int(job["seed"]))
        faults = _faults(job)
        episode.faults = FaultInjector.of(faults)
        writer = open_writer(partial, episode, seed=int(job["seed"]),
                             **({"faults": [f.describe() for f in faults]} if faults else {}))
        outcome = record_episode(episode, writer, ScriptedOperator, idle_stop=job.get("idle_stop"))
        sim_time = episode.time
    os.replace(partial, path)
    policy, reports = learn([path], skills=SkillRegistry())
    model = policy.models[0]
    return {"success": True, "class": "success", "demo_outcome": outcome.reason.value,
            "demo_success": outcome.success, "sim_time": round(sim_time, 3),
            "states": len(model.states), "transitions": len(model.transitions),
            "behaviours": list(model.behaviours), "warnings": [w for r in reports for w in r.warnings][:20],
            "policy_text": dump_policy(policy), "strategy": subject.strategy,
            "primitives": bool(subject.primitives)}


def _faults(job: Mapping[str, Any]) -> list[Any]:
    from sim.faults import Fault

    return [Fault.from_mapping(f) for f in job.get("faults") or ()]


def episode_job(job: Mapping[str, Any]) -> dict[str, Any]:
    from sim.experiment.classify import RunSummary
    from sim.experiment.jobs import kept_runlog, policy_error, policy_file, stop_scale
    from sim.panel_installation.run import compile_for, run_episode

    policy_path = policy_file(job["policy_text"])
    try:
        compiled = compile_for(policy_path, job.get("guards"), job.get("perception"))
    except ValueError as err:
        return policy_error(err)
    subject = _subject(job)
    takeover = _takeover(job)
    log_path = Path(job["runlog"])
    log_path.parent.mkdir(parents=True, exist_ok=True)
    summary = RunSummary()
    result = run_episode(compiled, subject=subject, seed=int(job["seed"]), panels=int(job["panels"]),
                         task=job["task"], tick_hz=float(job.get("tick_hz", 30.0)), log_path=log_path,
                         perception=job.get("camera"), noise=_noise(job), idle_stop=job.get("idle_stop"),
                         log_sink=summary, policy=job["policy"], guards=job.get("guards"),
                         experiment=job.get("id"), faults=_faults(job), oracle=bool(job.get("oracle", True)),
                         stop_scale=stop_scale(job), takeover=takeover)
    outcome = dict(result.outcome)
    cls, why = summary.classify({**outcome, "t": round(result.sim_time, 3)})
    runlog = kept_runlog(job, log_path, bool(result.success))
    return {"success": bool(result.success), "class": cls, "why": why, "reason": outcome.get("reason"),
            "sim_time": round(result.sim_time, 3), "ticks": result.ticks, "strategy": subject.strategy,
            "safety_violations": int(outcome.get("safety_violations", 0) or 0),
            "worker_contacts_at_rest": int(outcome.get("worker_contacts_at_rest", 0) or 0),
            "min_safety_margin": outcome.get("min_safety_margin"), "runlog": runlog, "summary": summary.to_json(),
            **({"faults": outcome["faults"]} if outcome.get("faults") else {}),
            **({"oracle": result.oracle} if result.oracle is not None else {}),
            **({"referee": outcome["referee"]} if outcome.get("referee") else {}),
            **({"correction": result.correction, "takeovers": result.takeovers} if takeover is not None else {})}


def _takeover(job: Mapping[str, Any]) -> Any:
    """The job's ``takeover`` (``{operator, after}``: the operator takes the robot when the executive is stuck for
    ``after`` seconds, and the correction recording goes to the job's ``correction`` path) as ``run_episode`` takes
    it; None when the job has none."""
    spec = job.get("takeover")
    if not spec:
        return None
    from sim.panel_installation.run import TakeoverRun

    path = Path(job["correction"])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)  # a recording of an attempt that was killed before its record was written
    return TakeoverRun(str(spec["operator"]), after=float(spec["after"]), correction=path)
