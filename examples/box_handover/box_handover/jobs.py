"""The box hand-over's experiment jobs (``sim.experiment``): a demonstration by the scripted operator, learned at
once (:func:`record_job`), and one episode under the executive (:func:`episode_job`). A job and its result are
JSON-ready mappings; the job names the subject, the seed, the task file and where to write."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from executive.learning import learn
from executive.policy import dump_policy
from sim.experiment.classify import RunSummary
from sim.experiment.jobs import kept_runlog, policy_error, policy_file
from skills.registry import SkillRegistry

from box_handover.episode import compile_policy, record, run_episode
from box_handover.world import HandoverWorld


def record_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """Record the demonstration of ``job["subject"]``/``job["seed"]`` to ``job["recording"]`` and learn it."""
    path = Path(job["recording"])
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".partial")
    with HandoverWorld(job["task"], subject=int(job["subject"]), seed=int(job["seed"])) as world:
        outcome = record(world, partial)
    os.replace(partial, path)
    policy, reports = learn([path], skills=SkillRegistry())
    model = policy.models[0]
    return {"success": True, "class": "success", "demo_outcome": outcome.reason, "demo_success": outcome.success,
            "sim_time": round(outcome.t, 3), "states": len(model.states), "transitions": len(model.transitions),
            "behaviours": list(model.behaviours), "warnings": [w for r in reports for w in r.warnings][:20],
            "policy_text": dump_policy(policy)}


def episode_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """Run the job's policy (``policy_text``) on its subject and seed; the result's ``class`` and ``why`` from the
    run log and the outcome (``sim.experiment.classify``)."""
    with HandoverWorld(job["task"], subject=int(job["subject"]), seed=int(job["seed"])) as world:
        try:
            compiled = compile_policy(policy_file(job["policy_text"]), job.get("guards"), job.get("perception"),
                                      world.task.robot)
        except ValueError as err:
            return policy_error(err)
        log_path = Path(job["runlog"])
        log_path.parent.mkdir(parents=True, exist_ok=True)
        summary = RunSummary()
        result = run_episode(compiled, world, log_path=log_path, log_sink=summary, policy=job["policy"],
                             guards=job.get("guards"), experiment=job.get("id"), oracle=bool(job.get("oracle", True)))
    outcome = dict(result.outcome)
    cls, why = summary.classify({**outcome, "t": round(result.sim_time, 3)})
    return {"success": result.success, "class": cls, "why": why, "reason": outcome.get("reason"),
            "sim_time": round(result.sim_time, 3), "ticks": result.ticks,
            "runlog": kept_runlog(job, log_path, result.success), "summary": summary.to_json(),
            **({"oracle": result.oracle} if result.oracle is not None else {})}
