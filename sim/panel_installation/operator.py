"""Operators for demonstrations: who calls the robot's skills while a simulated worker does their half.

:class:`ScriptedOperator` calls a skill when a competent person would, after the subject's reaction delay: grasp
when the worker presents the panel at the cup, position (slot) once the worker has let go and stepped back, release
once the panel holds the strategy's number of nails, reposition after the release (robot motions only
once the worker is clear of the robot). Some subjects' operators call the
primitives one by one (arm, then chassis). :class:`InteractiveOperator` takes the same calls from stdin lines
(``g`` grasp, ``p`` position, ``r`` release, ``b`` reposition / back, ``q`` quit).

Both run one skill at a time, stepping it before every physics step (an ``Episode.pre_step_hooks`` entry), and
report each call through ``on_call(t, name, params)`` at its start time (the recorder writes a behaviour record).

**Recovery.** A skill that fails because the cup lost its load (the vacuum failed, the worker tore the panel off) ends
the episode as ``skill_failure`` only when nobody will bring the panel again: when the worker's strategy has
``on_drop`` steps (``sim.panel_installation.strategy``) the failure is noted (``SkillRunner.failures``) and the episode
goes on. The scripted operator then backs off to where it receives (``reposition``, once the worker is clear) and
grasps the same panel again when it is presented; a person at the keyboard does the same with ``b`` and ``g``.
At most :data:`MAX_RECOVERIES` lost grips per panel are recovered; the next one ends the episode as today.
"""

from __future__ import annotations

import queue
import sys
import threading
from collections.abc import Callable, Mapping
from typing import Any, TextIO

from executive.catalogue import SkillStatus, UnknownSkillError
from executive.debounce import Debounce
from executive.safety import SafetyLayer
from executive.world import SemanticGraph
from sim.faults import out_of_reach
from sim.outcome import Reason
from sim.panel_installation.episode import Episode
from sim.panel_installation.safety import safety_layer
from skills import primitives, registry, tasks  # noqa: F401  (imported up front: not inside an episode's first call)
from skills.skill import Skill

OnCall = Callable[[float, str, dict[str, Any]], None]

_SAFE_START = 0.5
"""A competent operator starts the robot only when the worker is at least this far from it (m)."""
MAX_RECOVERIES = 3
"""Lost grips of one panel an operator recovers from; the next ends the episode (``skill_failure``)."""


def lost_load(message: str) -> bool:
    """Whether a skill's failure message says the cup lost what it held (``skills.tasks.LOST_PANEL``)."""
    return tasks.LOST_PANEL in message


def make_skill(name: str, episode: Episode) -> Skill:
    """A skill by registered name for this episode's robot (falls back to the shipped classes while the
    ``wrc.skills`` entry points are not installed); with every goal out of reach when an ``unreachable`` fault of
    the episode names it (``sim.faults``)."""
    model = out_of_reach(episode.model) if episode.faults.unreachable_for(name) else episode.model
    try:
        return registry.make(name, model=model)
    except UnknownSkillError:
        shipped: dict[str, type[Skill]] = {
            "grasp": tasks.Grasp, "position": tasks.Position, "release": tasks.Release,
            "reposition": tasks.Reposition, "attach": primitives.Attach, "detach": primitives.Detach,
            "arm_to_configuration": primitives.ArmToConfiguration,
            "chassis_to_location": primitives.ChassisToLocation,
        }
        if name not in shipped:
            raise
        return shipped[name](model)


class SkillRunner:
    """Runs a queue of skill calls one after another on an episode's robot (a pre-step hook), every one under the
    safety layer (``sim.panel_installation.safety``): a motion that a motion guard forbids is held at rest and goes on
    once the guards hold again, whoever asked for it.

    A failed skill ends the episode (``skill_failure``), but for a lost load that the worker will bring again
    (``Episode.recovers``, at most :data:`MAX_RECOVERIES` times per episode panel), and for any failure when
    ``retry`` (a person at the keyboard, who may call the skill again): that failure is only noted in ``failures``
    (``(t, skill, message)``) and passed to ``on_failure``."""

    def __init__(self, episode: Episode, on_call: OnCall | None = None,
                 safety: SafetyLayer | None | bool = True,
                 on_failure: Callable[[float, str, str], None] | None = None, *, retry: bool = False) -> None:
        self.episode = episode
        self.retry = retry
        self.on_call = on_call
        self.on_failure = on_failure
        self.failures: list[tuple[float, str, str]] = []
        self.safety: SafetyLayer | None = safety_layer(episode) if safety is True else (safety or None)
        self.queue: list[tuple[str, dict[str, Any]]] = []
        self.active: Any = None
        self.active_name = ""
        self.last: tuple[str, SkillStatus] | None = None
        episode.pre_step_hooks.append(self._step)

    @property
    def busy(self) -> bool:
        return self.active is not None or bool(self.queue)

    def call(self, *calls: tuple[str, Mapping[str, Any]]) -> None:
        """Queue skill calls (started on the next physics step, in order)."""
        self.queue.extend((name, dict(params)) for name, params in calls)

    def _step(self, episode: Episode) -> None:
        if self.active is None:
            if not self.queue:
                return
            name, params = self.queue.pop(0)
            skill = make_skill(name, episode)
            skill.setup(episode.robot)
            episode.behaviour_started(name, params)
            if self.on_call is not None:
                self.on_call(episode.time, name, params)
            skill.start(params)
            self.active = self.safety.watch(skill, params) if self.safety is not None else skill
            self.active_name = name
        status = self.active.step()
        if status is SkillStatus.RUNNING:
            return
        self.last = (self.active_name, status)
        if status is SkillStatus.FAILURE:
            message = self.active.feedback_message
            if self.retry or (lost_load(message) and episode.recovers
                              and len(self.failures) < MAX_RECOVERIES * episode.task.panels):
                self.failures.append((round(episode.time, 6), self.active_name, message))
                if self.on_failure is not None:
                    self.on_failure(episode.time, self.active_name, message)
            else:
                episode.fail(Reason.SKILL_FAILURE, skill=self.active_name, message=message)
            self.queue.clear()
        self.active = None


class ScriptedOperator:
    """A competent operator following the episode's subject and strategy.

    Call :meth:`tick` with the current ground truth at the operator's rate (the recorder does it every frame).
    """

    def __init__(self, episode: Episode, on_call: OnCall | None = None) -> None:
        if episode.subject is None or episode.strategy is None:
            raise ValueError("reset the episode with a subject before creating its operator")
        self.episode = episode
        self.subject = episode.subject
        self.release_after = episode.strategy.release_after_nails
        self.runner = SkillRunner(episode, on_call)
        self.panel = 0
        self.phase = "grasp"
        self.recoveries = 0
        """Lost grips of the current panel recovered from."""
        self._recovering = False
        """The next ``reposition`` backs off to grasp the same panel again (after a lost grip)."""
        self._wanted = Debounce()
        """How long the next call has been wanted (the subject's reaction delay)."""

    def _want(self, graph: SemanticGraph) -> bool:
        e, k = self.episode, self.panel
        panel = f"panel_{k}"
        rels = graph.relations
        worker_on = ("holding", "worker", panel) in rels or ("contact", *sorted(("worker", panel))) in rels
        if self.phase == "grasp":
            presented = ("holding", "worker", panel) in rels and ("contact", *sorted(("robot", panel))) in rels
            # After a lost grip, only once the worker presents it again and waits (not while they pass the cup).
            return presented and (not self.recoveries or e.worker.activity == "waiting: robot_attached")
        if self.phase == "position":
            return (("attached", "robot", panel) in rels and not worker_on
                    and e.semantics.worker_robot_distance() >= _SAFE_START)
        if self.phase == "release":
            return e.scene.nails_in(k) >= self.release_after
        if self.phase == "reposition":
            return e.robot.held_body is None and e.semantics.worker_robot_distance() >= _SAFE_START
        return False

    def _calls(self) -> list[tuple[str, dict[str, Any]]]:
        k, prim = self.panel, self.subject.primitives
        if self.phase == "grasp":
            return [("grasp", {})]
        if self.phase == "position":
            if prim:
                return [("arm_to_configuration", {"configuration": "installation"}),
                        ("chassis_to_location", {"location": f"installation_{k}"})]
            return [("position", {"slot": k})]
        if self.phase == "release":
            return [("release", {})]
        if prim:
            return [("chassis_to_location", {"location": "receiving"}),
                    ("arm_to_configuration", {"configuration": "receiving"})]
        return [("reposition", {})]

    _NEXT = {"grasp": "position", "position": "release", "release": "reposition", "reposition": "grasp"}

    def _lost_grip(self) -> None:
        """The panel the robot was to carry is gone from its cup without a release, and the worker will bring it
        again: the operator goes back to receive it (``reposition``, or ``grasp`` where it stands)."""
        e = self.episode
        if self.phase not in ("position", "release") or e.robot.held_body is not None:
            return
        if not e.recovers or self.recoveries >= MAX_RECOVERIES:
            return
        self._wanted.reset()
        if e.scene.nails_in(self.panel):  # nailed: the wall holds it; as good as released
            self.phase = "reposition"
            return
        self.recoveries += 1
        if e.robot.suction_active:  # the primitives do not watch the load: switch the idle cup off first
            self.runner.call(("detach", {}))
        if e.robot_at_receiving():
            self.phase = "grasp"
        else:
            self.phase, self._recovering = "reposition", True

    def tick(self, graph: SemanticGraph) -> None:
        """Decide (non-blocking) whether to call the next skill."""
        if self.runner.busy or self.panel >= self.episode.task.panels:
            return
        if self.runner.last is not None and self.runner.last[1] is SkillStatus.FAILURE and self.episode.finished:
            return
        self._lost_grip()
        t = self.episode.time
        if not self._want(graph):
            self._wanted.reset()
            return
        delay = self.subject.reaction_delay if self.phase != "reposition" else self.subject.reaction_delay * 0.5
        if not self._wanted.update(True, t, seconds=delay):
            return
        self.runner.call(*self._calls())
        self._wanted.reset()
        if self.phase == "reposition" and self._recovering:
            self._recovering = False
            self.phase = "grasp"
            return
        if self.phase == "reposition":
            self.panel += 1
            self.recoveries = 0
        self.phase = self._NEXT[self.phase]

    def status(self) -> str:
        return f"operator: next {self.phase} (panel {self.panel})"


def _read_lines(stream: TextIO, lines: queue.Queue[str | None]) -> None:
    for line in stream:
        lines.put(line.strip().lower())
    lines.put(None)


class StatusLine:
    """The operator's status and the messages above it, on one stream. On a terminal the status is one line redrawn
    in place and a message first clears it, then the status is drawn again below; elsewhere (a pipe, a file) each
    new status is a line of its own, written only when it changes."""

    def __init__(self, stream: TextIO, live: bool | None = None) -> None:
        self.stream = stream
        self.live = stream.isatty() if live is None else live
        self._shown = ""
        self._last = ""

    def show(self, clock: str, text: str) -> None:
        """The status ``text`` at ``clock`` (``[  12.00 s]``)."""
        if self.live:
            self._shown = f"{clock} {text}"
            self.stream.write(f"\r{self._shown}\x1b[K")
        elif text != self._last:
            self.stream.write(f"{clock} {text}\n")
        self._last = text
        self.stream.flush()

    def say(self, message: str) -> None:
        """A message on a line of its own (the status line is cleared first and drawn again after it)."""
        if self.live and self._shown:
            self.stream.write("\r\x1b[K")
        self.stream.write(message + "\n")
        if self.live and self._shown:
            self.stream.write(self._shown)
        self.stream.flush()

    def close(self) -> None:
        """End the status line (on a terminal: the cursor to the next line)."""
        if self.live and self._shown:
            self.stream.write("\n")
            self.stream.flush()
        self._shown = ""


class InteractiveOperator:
    """Skill calls typed on stdin, one per line: g, p, r, b; q quits. Works with piped input and over ssh.

    A call that fails (a grasp before the panel is presented) is said and noted; the session goes on and the
    operator may call it again. :meth:`keys` says which keys make sense now. The end of the input (a pipe that
    closes, Ctrl-D) is the operator's last word: :attr:`input_ended`; the recorder then lets the queued calls finish
    and ends the session once nothing more happens."""

    KEYS = {"g": "grasp", "p": "position", "r": "release", "b": "reposition"}
    HELP = "keys: g grasp, p position, r release, b reposition (back to receiving), q quit; each then Enter"

    def __init__(self, episode: Episode, on_call: OnCall | None = None, stream: TextIO | None = None,
                 out: StatusLine | TextIO | None = None) -> None:
        self.episode = episode
        self.runner = SkillRunner(episode, on_call, retry=True)
        self.runner.on_failure = self._failed
        self.quit = False
        self.input_ended = False
        self.line = out if isinstance(out, StatusLine) else StatusLine(out or sys.stderr)
        """Where the operator is told what happens (its stream, ``out``, is :attr:`out`)."""
        self.out: TextIO = self.line.stream
        self._lines: queue.Queue[str | None] = queue.Queue()
        source = stream or sys.stdin
        # The reader thread holds only the stream and the queue, never the operator: a thread still blocked on a
        # terminal at exit then keeps no skill (and no Ruckig instance of the bindings) alive past the session.
        threading.Thread(target=_read_lines, args=(source, self._lines), daemon=True).start()

    def _failed(self, t: float, skill: str, message: str) -> None:
        self.line.say(f"[{t:7.2f} s] {skill} failed: {message} (the recording goes on: call it again when it can "
                     "work)")

    def tick(self, graph: SemanticGraph) -> None:
        """Take the keys typed since the last tick."""
        while True:
            try:
                line = self._lines.get_nowait()
            except queue.Empty:
                return
            if line is None:
                self.input_ended = True
                return
            for key in line:
                if key == "q":
                    self.quit = True
                    return
                if key in self.KEYS:
                    name = self.KEYS[key]
                    params = {"slot": self.episode.next_slot()} if name == "position" else {}
                    self.runner.call((name, params))
                    self.line.say(f"[{self.episode.time:7.2f} s] -> {name} {params or ''}".rstrip())
                elif key.strip():
                    self.line.say(f"unknown key {key!r}: {self.HELP}")

    def keys(self) -> str:
        """Which keys make sense now, from what the robot holds and where it is, and what the worker does."""
        e = self.episode
        if self.runner.busy:
            name = self.runner.active_name if self.runner.active is not None else self.runner.queue[0][0]
            return f"wait: the robot runs {name} (q quits)"
        k = e.next_slot()
        if k >= e.task.panels:
            return "every panel is up (q quits)"
        panel = f"panel_{k}"
        rels = e.ground_truth().relations
        if e.robot.held_body is None:
            if not e.robot_at_receiving():
                return "b: back to receiving"
            if ("holding", "worker", panel) in rels and ("contact", *sorted(("robot", panel))) in rels:
                return f"g: grasp {panel}"
            return f"wait for the worker to present {panel} (then g)"
        nails = e.scene.nails_in(k)
        needed = e.strategy.release_after_nails if e.strategy is not None else 1
        if nails >= needed:
            return "r: release"
        return f"p: position {panel} at slot {k}" + (f" ({nails}/{needed} nails; r once {needed})" if nails else "")

    def status(self) -> str:
        """The robot's call, the worker's activity and the keys that make sense now."""
        running = self.runner.active_name if self.runner.active is not None else "idle"
        return f"robot: {running}; worker: {self.episode.worker.activity}; {self.keys()}"
