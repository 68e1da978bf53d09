"""Recording demonstrations: runs an episode with an operator and writes a ``wrc-demo/1`` recording as it goes.

Every record is flushed when written (:class:`executive.recording.RecordingWriter`), so a crash leaves a valid
recording of everything before it; Ctrl-C (KeyboardInterrupt) writes an ``interrupted`` outcome and closes, and so
do an interactive operator's ``q`` and the end of their input once nothing more happens (:data:`END_OF_INPUT_IDLE`).
Frames carry the ground-truth relations and the monitored variables; with ``observe`` every perception instant also
carries the robot's view: ``observed`` (entity ids) and ``observed_relations``.
"""

from __future__ import annotations

import os
import time as wallclock
from collections.abc import Callable
from typing import Any, Protocol, TextIO

from executive.debounce import Debounce
from executive.recording import RecordingWriter
from executive.world import SemanticGraph
from sim.outcome import Outcome, Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.operator import StatusLine

END_OF_INPUT_IDLE = 2.0
"""Seconds of simulated time with nothing moving after an interactive operator's input ended (and the calls typed
were done) that end the session: the outcome ``interrupted`` ``by`` ``end of input``."""


class Operator(Protocol):
    def tick(self, graph: SemanticGraph) -> None: ...


def open_writer(path: str | os.PathLike[str], episode: Episode, *, sink: Any = None, **extra: Any) -> RecordingWriter:
    """A recording writer with this episode's header (entities, relation kinds, variables, subject); ``sink``: also
    given every record (a live viewer)."""
    assert episode.subject is not None and episode.strategy is not None
    return RecordingWriter(
        path, task=episode.task.name, robot="robot", entities=episode.entities, relations=episode.relation_kinds,
        variables=episode.variables_units, sink=sink, subject=episode.subject.describe(), strategy=episode.strategy.name,
        panels=episode.task.panels, rates={"record_hz": episode.task.record_hz,
                                           "perception_hz": episode.task.perception_hz}, **extra)


def _interrupted(episode: Episode, by: str) -> Outcome:
    """The outcome of a session someone ended: what the episode says so far (panels, safety), and who ended it."""
    return Outcome(False, Reason.INTERRUPTED, round(episode.time, 6), {**episode.outcome().details, "by": by})


def _still(episode: Episode) -> bool:
    """Nothing moves: the robot at rest with nothing commanded, the worker waiting or done."""
    activity = str(episode.worker.activity)
    still = (not episode.robot.commanded_motion
             and episode.semantics.robot_speed() <= episode.task.referee.moving_speed)
    return still and (activity.startswith("waiting") or activity == "done")


def _idle(episode: Episode, graph: frozenset[Any], idle: Debounce) -> None:
    """Counts how long the world has been idle with ``graph`` unchanged; fails the episode as a deadlock once it has
    been for ``idle.seconds``."""
    if idle.update(_still(episode), episode.time, graph):
        episode.fail(Reason.DEADLOCK, idle_for=round(idle.held_for(episode.time), 3),
                     worker=str(episode.worker.activity))


def record_episode(episode: Episode, writer: RecordingWriter, operator_factory: Callable[..., Operator], *,
                   observe: bool = True, realtime: bool = False, status: TextIO | StatusLine | None = None,
                   max_time: float | None = None, idle_stop: float | None = None) -> Outcome:
    """Run the (already reset) episode to its end, writing frames, behaviour calls and the outcome.

    Args:
        operator_factory: ``f(episode, on_call)`` returning an operator (scripted or interactive).
        observe: Also record the robot's observation at the perception rate.
        realtime: Pace the simulation to the wall clock (for interactive operators).
        status: Where to show the operator's status once a second of sim time (a stream or a
            :class:`~sim.panel_installation.operator.StatusLine`; None: silent).
        idle_stop: End as a ``deadlock`` once the robot has been at rest (nothing commanded to move), the worker
            waiting or done and the true semantic graph unchanged for this many seconds (as
            ``sim.panel_installation.run.IdleStop``).
        max_time: Stop (as ``incomplete``) after this much sim time.
    """
    def on_call(t: float, name: str, params: dict[str, Any]) -> None:
        writer.behaviour(t, name, params)

    operator = operator_factory(episode, on_call)
    runner = getattr(operator, "runner", None)
    if runner is not None and runner.safety is not None:
        # The safety layer's holds and resumes go into the recording (records of kind "safety").
        runner.safety.on_event = lambda kind, skill, detail: writer.record(
            "safety", episode.time, event=kind, skill=skill, detail=detail)
    if runner is not None:
        # A lost grip the operator recovers from does not end the episode: a record of kind "skill_failure" says it.
        told = runner.on_failure

        def failed(t: float, skill: str, message: str) -> None:
            writer.record("skill_failure", t, skill=skill, message=message)
            if told is not None:
                told(t, skill, message)

        runner.on_failure = failed
    line = status if isinstance(status, StatusLine) or status is None else StatusLine(status)
    task = episode.task
    steps_per_frame = max(1, int(round(task.physics_hz / task.record_hz)))
    frames_per_view = max(1, int(round(task.record_hz / task.perception_hz)))
    start = wallclock.monotonic()
    frame = 0
    outcome: Outcome | None = None
    idle = Debounce(idle_stop or 0.0, at_once=False)
    after_input = Debounce(END_OF_INPUT_IDLE, at_once=False)
    ended_by = ""
    try:
        while not episode.finished and not getattr(operator, "quit", False):
            if max_time is not None and episode.time >= max_time:
                break
            input_over = getattr(operator, "input_ended", False) and not (runner is not None and runner.busy)
            graph = episode.ground_truth()
            extra: dict[str, Any] = {}
            observed = None
            if observe and frame % frames_per_view == 0:
                view = episode.observe()
                observed = view.entities
                extra["observed_relations"] = [list(r) for r in sorted(view.relations)]
            writer.frame(episode.time, graph.relations, episode.variables(), observed=observed, **extra)
            operator.tick(graph)
            if idle_stop is not None:
                _idle(episode, graph.relations, idle)
            if input_over and after_input.update(_still(episode), episode.time, graph.relations):
                ended_by = "end of input"
                break
            if line is not None and frame % int(task.record_hz) == 0:
                line.show(f"[{episode.time:7.2f} s]", getattr(operator, "status", lambda: "")())
            episode.step_physics(steps_per_frame)
            frame += 1
            if realtime and not input_over:
                ahead = episode.time - (wallclock.monotonic() - start)
                if ahead > 0:
                    wallclock.sleep(ahead)
        if ended_by:
            outcome = _interrupted(episode, ended_by)
        elif getattr(operator, "quit", False):
            outcome = _interrupted(episode, "operator")
        else:
            outcome = episode.outcome()
    except KeyboardInterrupt:
        outcome = _interrupted(episode, "keyboard")
    finally:
        if outcome is not None:
            writer.frame(episode.time, episode.ground_truth().relations, episode.variables())
            writer.record("outcome", episode.time, **outcome.record_fields())
        writer.close()
        if line is not None:
            line.close()
    return outcome
