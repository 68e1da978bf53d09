"""The window installation task as a plugin (``sim.taskplugin``): a UGV brings a window, a KUKA iiwa with a suction
cup picks it from the deck and installs it (``sim/window_installation/window_installation.yaml``; the world:
``sim.window_installation.world``; the shipped policies: ``policies/window_installation/``). A team of two robots, no
worker: experiments evaluate given policies over drawn trials. Heavy imports happen inside the functions: ``wrc tasks``
loads this module without PyBullet.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.taskplugin import TaskInfo, TaskPlugin


class WindowInstallation(TaskPlugin):
    """The window installation task (the UGV and the iiwa)."""

    name = "window_installation"
    description = "a UGV brings a window; a KUKA iiwa with a suction cup picks it from the deck and installs it"
    task_package = "sim.window_installation"
    task_folder = ""
    renamed_from = ("window",)
    handlers = {"record_main": "sim.window_installation.run:record_main",
                "run_main": "sim.window_installation.run:run_main",
                "episode_job": "sim.window_installation.plugin:episode_job"}

    def info(self, task: str | Path) -> TaskInfo:
        from sim.window_installation.task import FAULT_KINDS, load_window_task

        loaded = load_window_task(task)
        return TaskInfo(tick_hz=loaded.tick_hz, agents=tuple(loaded.agents), evaluation_keys=frozenset({"faults"}),
                        fault_kinds=frozenset(FAULT_KINDS),
                        run_options=frozenset({"agent_policy", "fault", "tick_hz", "rerun", "rerun_connect",
                                                "log_poses"}))

    def shipped_policies(self, task: str | Path) -> dict[str, str]:
        from sim.window_installation.task import load_window_task

        return {agent: str(self.shipped(f"{agent}.yaml")) for agent in load_window_task(task).agents}


def episode_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """One episode of the team, each robot run by its own executive; the result carries the world's stage flags
    (``stages``: stage -> reached) and times."""
    import json

    from sim.experiment.classify import RunSummary
    from sim.experiment.jobs import kept_runlog, policy_error, policy_file
    from sim.faults import Fault
    from sim.window_installation.run import load_agents, run_window
    from sim.window_installation.world import WindowWorld

    texts = json.loads(job["policy_text"])
    policies = {agent: policy_file(text) for agent, text in texts.items()}
    with WindowWorld(job["task"]) as world:
        try:
            compiled = load_agents(policies, job.get("guards"), job.get("perception"), world.task.agents)
        except ValueError as err:
            return policy_error(err)
        log_path = Path(job["runlog"])
        log_path.parent.mkdir(parents=True, exist_ok=True)
        summary = RunSummary()
        outcome, results = run_window(compiled, seed=int(job["seed"]), world=world, log_path=log_path,
                                      tick_hz=float(job["tick_hz"]) if job.get("tick_hz") else None,
                                      log_sink=summary, policy=job["policy"], guards=job.get("guards"),
                                      experiment=job.get("id"), oracle=bool(job.get("oracle", True)),
                                      faults=[Fault.from_mapping(f) for f in job.get("faults") or ()])
    fields = outcome.record_fields()
    reason = "panel_dropped" if outcome.reason == "window_dropped" else outcome.reason  # the window is a panel
    cls, why = summary.classify({**fields, "reason": reason, "t": round(outcome.t, 3), "entity": fields.get("contact"),
                                 "panel": "the window", "skill": fields.get("skill")})
    runlog = kept_runlog(job, log_path, bool(outcome.success))
    return {"success": bool(outcome.success), "class": cls, "why": why, "reason": outcome.reason,
            "sim_time": round(outcome.t, 3), "ticks": sum(r.ticks for r in results.values()),
            "stages": fields["stages"], "stage_times": fields["stage_times"], "runlog": runlog,
            "summary": summary.to_json(), **{k: fields[k] for k in ("faults", "drops") if k in fields},
            **_team_oracle(results)}


def _team_oracle(results: Mapping[str, Any]) -> dict[str, Any]:
    """The oracle fields of a team episode's result: every robot's oracle summary added up as one episode, with each
    robot's under ``agents`` (nothing when the runs had no oracle)."""
    from executive.oracle import merge_summaries

    per_agent = {agent: r.oracle for agent, r in results.items() if r.oracle is not None}
    if not per_agent:
        return {}
    return {"oracle": {**merge_summaries(per_agent.values(), one_episode=True), "agents": per_agent}}
