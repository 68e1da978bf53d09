"""The work of an experiment, one job at a time: record (and learn) a demonstration, or run one episode.

A job is a JSON-ready dict and so is its result, so a job runs the same in a local worker process and on a Ray
cluster node. Each job builds its own world (an :class:`~sim.episode.Episode` costs ~50 ms to build; reusing one
across episodes is not bit-for-bit repeatable, and results must not depend on which worker ran what before).
Policies travel as text (a cluster node need not see the experiment folder); recordings and run logs are written
to the paths the job names.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.experiment.classify import RunSummary


def run_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """Run one job; never raises for a problem inside the job (it becomes the result's ``error``)."""
    start = time.perf_counter()
    try:
        if job["kind"] == "record":
            result = _record(job)
        elif job["kind"] == "episode":
            result = _episode(job)
        else:
            raise ValueError(f"unknown job kind {job['kind']!r}")
    except Exception as err:  # noqa: BLE001 - a job's failure is data for the results, not a crash of the run
        result = {"success": False, "class": "error", "why": f"{type(err).__name__}: {err}",
                  "traceback": traceback.format_exc(limit=6)[-2000:]}
    result["wall"] = round(time.perf_counter() - start, 3)
    return result


def _subject(job: Mapping[str, Any]) -> Any:
    from sim.worker import Subject

    subject = Subject.draw(int(job["subject"]), int(job["seed"]), job.get("strategy"))
    if job.get("plain"):
        subject = subject.plain()
    overrides = dict(job.get("overrides") or {})
    if overrides:
        subject = subject.with_overrides(**overrides)
    return subject


def _noise(job: Mapping[str, Any]) -> Any:
    from sim.perception import Noise

    noise = job.get("noise") or {}
    return Noise(float(noise.get("miss", 0.0)), float(noise.get("false", 0.0))) if noise else None


def _record(job: Mapping[str, Any]) -> dict[str, Any]:
    from executive.learning import learn
    from executive.policy import dump_policy
    from sim.episode import Episode
    from sim.operator import ScriptedOperator
    from sim.recorder import open_writer, record_episode
    from skills.registry import SkillRegistry

    path = Path(job["recording"])
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".partial")
    subject = _subject(job)
    with Episode(job["task"], panels=int(job["panels"]), perception=job.get("camera"),
                 noise=_noise(job)) as episode:
        episode.reset(subject, seed=int(job["seed"]))
        writer = open_writer(partial, episode, seed=int(job["seed"]))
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


_POLICY_CACHE: dict[str, str] = {}


def _policy_file(text: str) -> str:
    """The policy text as a file in this process's temporary folder (written once per distinct text)."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    if digest not in _POLICY_CACHE:
        folder = Path(tempfile.gettempdir()) / f"wrc-experiment-{os.getpid()}"
        folder.mkdir(parents=True, exist_ok=True)
        target = folder / f"{digest}.yaml"
        target.write_text(text, encoding="utf-8")
        _POLICY_CACHE[digest] = str(target)
    return _POLICY_CACHE[digest]


def _faults(job: Mapping[str, Any]) -> list[Any]:
    from sim.faults import Fault

    return [Fault.from_mapping(f) for f in job.get("faults") or ()]


def _episode(job: Mapping[str, Any]) -> dict[str, Any]:
    if job.get("scene", "panels") == "window":
        return _team_episode(job)
    from sim.run import compile_for, run_episode

    policy_path = _policy_file(job["policy_text"])
    try:
        compiled = compile_for(policy_path, job.get("guards"), job.get("perception"))
    except ValueError as err:
        problems = "; ".join(line.strip() for line in str(err).splitlines() if line.strip())
        return {"success": False, "class": "policy_error", "why": f"the policy does not compile: {problems}"[:600]}
    subject = _subject(job)
    log_path = Path(job["runlog"])
    log_path.parent.mkdir(parents=True, exist_ok=True)
    summary = RunSummary()
    result = run_episode(compiled, subject=subject, seed=int(job["seed"]), panels=int(job["panels"]),
                         task=job["task"], tick_hz=float(job.get("tick_hz", 30.0)), log_path=log_path,
                         perception=job.get("camera"), noise=_noise(job), idle_stop=job.get("idle_stop"),
                         log_sink=summary, policy=job["policy"], guards=job.get("guards"),
                         experiment=job.get("id"), faults=_faults(job), oracle=bool(job.get("oracle", True)),
                         stop_scale=_stop_scale(job))
    outcome = dict(result.outcome)
    cls, why = summary.classify({**outcome, "t": round(result.sim_time, 3)})
    runlog = _kept_runlog(job, log_path, bool(result.success))
    return {"success": bool(result.success), "class": cls, "why": why, "reason": outcome.get("reason"),
            "sim_time": round(result.sim_time, 3), "ticks": result.ticks, "strategy": subject.strategy,
            "safety_violations": int(outcome.get("safety_violations", 0) or 0),
            "worker_contacts_at_rest": int(outcome.get("worker_contacts_at_rest", 0) or 0),
            "min_safety_margin": outcome.get("min_safety_margin"), "runlog": runlog, "summary": summary.to_json(),
            **({"faults": outcome["faults"]} if outcome.get("faults") else {}),
            **({"oracle": result.oracle} if result.oracle is not None else {}),
            **({"referee": outcome["referee"]} if outcome.get("referee") else {})}


def _stop_scale(job: Mapping[str, Any]) -> float | None:
    """The job's ``robot.stop_limits_scale`` (None: the robot's own stop limits)."""
    scale = (job.get("robot") or {}).get("stop_limits_scale")
    return None if scale is None else float(scale)


def _kept_runlog(job: Mapping[str, Any], log_path: Path, success: bool) -> str | None:
    """The run log's path if the job's ``keep_runlogs`` (``all``, ``failures``: the default, ``none``) keeps it; else
    the file is deleted and None."""
    keep = job.get("keep_runlogs", "failures")
    if keep == "none" or (keep == "failures" and success):
        log_path.unlink(missing_ok=True)
        return None
    return str(log_path)


def _team_episode(job: Mapping[str, Any]) -> dict[str, Any]:
    """One episode of a task of several robots (the ``window`` scene), each robot run by its own executive; the
    result carries the world's stage flags (``stages``: stage -> reached) and times."""
    import json

    from sim.window.run import load_agents, run_window
    from sim.window.world import WindowWorld

    texts = json.loads(job["policy_text"])
    policies = {agent: _policy_file(text) for agent, text in texts.items()}
    with WindowWorld(job["task"]) as world:
        try:
            compiled = load_agents(policies, job.get("guards"), job.get("perception"), world.task.agents)
        except ValueError as err:
            problems = "; ".join(line.strip() for line in str(err).splitlines() if line.strip())
            return {"success": False, "class": "policy_error", "why": f"the policy does not compile: {problems}"[:600]}
        log_path = Path(job["runlog"])
        log_path.parent.mkdir(parents=True, exist_ok=True)
        summary = RunSummary()
        outcome, results = run_window(compiled, seed=int(job["seed"]), world=world, log_path=log_path,
                                      tick_hz=float(job["tick_hz"]) if job.get("tick_hz") else None,
                                      log_sink=summary, policy=job["policy"], guards=job.get("guards"),
                                      experiment=job.get("id"), oracle=bool(job.get("oracle", True)))
    fields = outcome.record_fields()
    reason = "panel_dropped" if outcome.reason == "window_dropped" else outcome.reason  # the window is a panel
    cls, why = summary.classify({**fields, "reason": reason, "t": round(outcome.t, 3), "entity": fields.get("contact"),
                                 "panel": "the window", "skill": fields.get("skill")})
    runlog = _kept_runlog(job, log_path, bool(outcome.success))
    return {"success": bool(outcome.success), "class": cls, "why": why, "reason": outcome.reason,
            "sim_time": round(outcome.t, 3), "ticks": sum(r.ticks for r in results.values()),
            "stages": fields["stages"], "stage_times": fields["stage_times"], "runlog": runlog,
            "summary": summary.to_json(), **_team_oracle(results)}


def _team_oracle(results: Mapping[str, Any]) -> dict[str, Any]:
    """The oracle fields of a team episode's result: every robot's oracle summary added up as one episode, with each
    robot's under ``agents`` (nothing when the runs had no oracle)."""
    from executive.oracle import merge_summaries

    per_agent = {agent: r.oracle for agent, r in results.items() if r.oracle is not None}
    if not per_agent:
        return {}
    return {"oracle": {**merge_summaries(per_agent.values(), one_episode=True), "agents": per_agent}}
