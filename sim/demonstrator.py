"""The scripted operator of a task's demonstration (``wrc record``): its calls made one after another, each once the
one before it has ended and its cue holds, each skill made by ``skills.registry`` and stepped by an
``executive.runtime.SkillDriver`` (one per robot) in the world's pre-step hooks, written to the recording with a
frame of the ground truth at the task's record rate and the outcome at the end. Names no task.

The world is a :class:`sim.taskworld.TaskWorld` with ``pre_step_hooks`` (``fn(world)`` before every physics step),
``step()`` and ``outcome()``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from executive.catalogue import SkillStatus
from executive.recording import RecordingWriter
from executive.runtime import SkillDriver
from skills import registry

Call = tuple[str, str, Mapping[str, Any]]
"""One call of a script: the robot (its agent id), the behaviour, its goal."""
Recover = Callable[[str, str, str], Sequence[Call]]
"""How the operator goes on after a failed call: ``recover(agent, skill, message)`` -> the calls to make next, before
the rest of the script (none: the failure ends the episode)."""


def demonstrate(world: Any, writer: RecordingWriter, script: Iterable[Call], *, robots: Mapping[str, Any],
                models: Mapping[str, Any], cue: Callable[[str], bool], name_agents: bool = True,
                started: Callable[[str, str], None] | None = None, recover: Recover | None = None) -> Any:
    """Drive ``robots`` (agent id -> the world's robot; ``models``: agent id -> its robot model) through
    ``script`` until the world is finished, and write the demonstration with ``writer`` (closed at the end). A call
    starts once the one before it has ended with SUCCESS and ``cue(behaviour)`` holds; a call ending otherwise fails
    the episode (``skill_failure``). ``name_agents``: each behaviour record names its robot (a recording of several
    robots); ``started(agent, behaviour)`` is told when a call starts. ``recover`` (:data:`Recover`): a failed call
    whose recovery gives calls is noted (a record of kind ``skill_failure``) and those calls come next. Returns the
    world's outcome."""
    drivers = {agent: SkillDriver() for agent in robots}
    world.pre_step_hooks.append(lambda w: [d.step() for d in drivers.values()])
    period = max(1, int(round(world.task.physics_hz / world.task.record_hz)))
    steps = 0
    queue = list(script)
    current: tuple[str, Any] | None = None
    try:
        while not world.finished:
            if current is not None and not drivers[current[0]].busy:
                if current[1].status is not SkillStatus.SUCCESS:
                    agent, skill = current
                    again = list(recover(agent, skill.name, skill.feedback_message)) if recover is not None else []
                    if not again:
                        world.fail("skill_failure", skill=skill.name, message=skill.feedback_message)
                        break
                    writer.record("skill_failure", world.time, skill=skill.name, message=skill.feedback_message,
                                  **({"agent": agent} if name_agents else {}))
                    queue[:0] = again
                current = None
            if current is None and queue and cue(queue[0][1]):
                agent, name, goal = queue.pop(0)
                skill = registry.make(name, model=models[agent])
                skill.setup(robots[agent])
                skill.start(goal)
                drivers[agent].run(skill, goal)
                writer.behaviour(world.time, name, goal, agent=agent if name_agents else None)
                if started is not None:
                    started(agent, name)
                current = (agent, skill)
            if steps % period == 0:
                writer.frame(world.time, world.ground_truth().relations, world.variables())
            world.step()
            steps += 1
        writer.frame(world.time, world.ground_truth().relations, world.variables())
        outcome = world.outcome()
        writer.record("outcome", world.time, **outcome.record_fields())
    finally:
        writer.close()
    return outcome
