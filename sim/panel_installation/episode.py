"""`Episode`: one run of the panel-installation task — physics, scene, robot, worker, semantics, perception, outcome.

The world is built once per :class:`Episode` and saved; :meth:`Episode.reset` restores it (docs/sim-stack-notes.md,
pitfall 12) and starts a subject. The episode advances in fixed physics steps (:meth:`step_physics`); before each
step it moves the worker and calls the ``pre_step_hooks`` (where a controller steps its running skill, one skill step
per physics step). At the monitor rate (the task's ``record_hz``) it checks safety (ISO/TS 15066 SSM), collisions and
dropped panels: the worker's current panel falling (no nail, held by nobody, below z 0.5) or torn from the robot's
cup while the worker holds it is a *drop* (listed in the outcome's ``drops``, each once); the worker recovers it if
its strategy has ``on_drop`` steps, and a fall ends the episode as ``panel_dropped`` if it has not.

The API the demonstration recorder and the executive use::

    episode = Episode("panel_installation", panels=1)
    episode.reset(Subject.draw(0, seed=1), seed=1)
    episode.pre_step_hooks.append(my_controller)      # called before every physics step
    while not episode.finished:
        episode.step_physics(8)
        graph = episode.ground_truth()                # SemanticGraph of the true relations
        view = episode.observe()                      # the robot's CameraView (entities, relations)
        ... episode.robot ...                         # SimRobot for skills (RobotInterface)
    print(episode.outcome())
"""

from __future__ import annotations

import importlib.resources
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from executive.debounce import Debounce
from executive.observability import Observability
from executive.observation import Observation
from executive.world import Entity, SemanticGraph, Vocabulary
from robot_models.model import RobotModel, load
from sim.faults import FaultInjector
from sim.outcome import Outcome, Reason
from sim.panel_installation.perception import CameraView, Noise, Perception
from sim.panel_installation.robot import SimRobot
from sim.panel_installation.scene import NAILS_PER_PANEL, RELATION_KINDS, Scene, entities
from sim.panel_installation.semantics import VARIABLES, Semantics
from sim.panel_installation.task import Task, load_task
from sim.panel_installation.worker import Strategy, Subject, Worker, load_strategy
from sim.physics import pybullet as p
from sim.physics import Physics
from sim.referee import Referee, StopBound
from sim.taskworld import TaskWorld

_OBSERVABILITY: Observability | None = None
_COLLIDERS = ("worker", "table", "wall", "floor")
"""Entities the robot and its load must never touch (a contact is a collision; with the worker only while the robot
moves), but for the intended contact of a held panel with the wall at its slot (:data:`INSTALLING`)."""
ARM_AT_REST = 0.05
"""rad: an arm joint this close to its receiving configuration is there (``Episode.robot_received``)."""
INSTALLING = (0.05, 5.0)
"""(m, deg): a held panel touching the wall is installing, not colliding, while its centre is within this distance
of its own slot's centre and its orientation within this angle of the slot's (the last centimetres of
``position``); anywhere else a held panel touching the wall is a collision like any other."""


class Episode(TaskWorld):
    """One world for repeated episodes (its relation kinds and variables: the scene's and the semantics').

    Args:
        task: A :class:`Task`, a task name or a YAML path.
        panels: Number of panels (default: the task's).
        gui: Open the PyBullet GUI.
        perception: ``segmentation`` or ``frustum`` (default: the task's camera mode).
        noise: Perception noise.
        stop_on_violation: End the episode at the first safety violation (default: record it and go on; the
            outcome is ``safety_stop`` either way).
        stop_scale: The robot's stop limits at this multiple of its motion limits (an experiment's
            ``robot.stop_limits_scale``; ``robot_models.model.RobotModel.with_stop_scale``, checked against the
            braking bounds); None: the stop limits of its ``robot.yaml``.
    Attributes:
        task, physics, scene, robot (SimRobot), worker, semantics, perception, model (RobotModel), strategy, subject.
        pre_step_hooks: callables ``fn(episode)`` run before every physics step.
    """

    RELATION_KINDS = RELATION_KINDS
    VARIABLES = VARIABLES

    def __init__(self, task: Task | str = "panel_installation", *, panels: int | None = None, gui: bool = False,
                 perception: str | None = None, noise: Noise | None = None,
                 stop_on_violation: bool = False, stop_scale: float | None = None) -> None:
        base = task if isinstance(task, Task) else load_task(task)
        self.task: Task = base.with_panels(panels) if panels is not None else base
        self.model: RobotModel = load(self.task.robot, stop_scale=stop_scale)
        self.physics = Physics(gui=gui, timestep=1.0 / self.task.physics_hz)
        self.scene = Scene(self.physics, self.task)
        self.robot = SimRobot(self.physics, self.model, "receiving", "receiving")
        self.scene.register(self.robot.body_id, "robot")
        self.worker = Worker(self.scene, self.robot)
        self.worker.robot_home = self.robot_received
        self.semantics = Semantics(self.scene, self.robot, self.worker, StopBound(self.model))
        self.perception = Perception(self.scene, self.robot, self.task.camera, mode=perception, noise=noise)
        self.stop_on_violation = stop_on_violation
        self.pre_step_hooks: list[Callable[[Episode], None]] = []
        self.post_step_hooks: list[Callable[[Episode], None]] = []
        self._receiving_q = self.model.full_configuration("receiving", "receiving")
        self.scene.settle(0.5)
        self._saved = self.physics.save()
        self.subject: Subject | None = None
        self.strategy: Strategy | None = None
        self._vocabulary: Vocabulary | None = None
        self._monitor_every = max(1, int(round(self.task.physics_hz / self.task.record_hz)))
        self._reset_bookkeeping()

    # -- vocabulary -----------------------------------------------------------------------------------------------
    @property
    def entities(self) -> list[Entity]:
        """The entities of this world (for a recording header)."""
        return entities(self.task.panels)

    @property
    def vocabulary(self) -> Vocabulary:
        """The entities and relation kinds as an :class:`executive.world.Vocabulary` (for matching)."""
        if self._vocabulary is None:
            self._vocabulary = Vocabulary.build(self.entities, self.relation_kinds)
        return self._vocabulary

    # -- life cycle -----------------------------------------------------------------------------------------------
    def _reset_bookkeeping(self) -> None:
        self._t0 = self.physics.time
        self._steps = 0
        self.referee = Referee(self.task.referee, self._monitor_every * self.physics.timestep)
        """The referee's record of this episode (``sim.referee``): its violations end the episode in safety_stop."""
        self._failure: Outcome | None = None
        self.semantics.invalidate()
        self._cache_step = -1
        self._cache_graph = SemanticGraph.of(())
        self._variables: dict[str, Any] = {}
        self._variables_key: tuple[int, float] | None = None
        self._complete = Debounce(0.5)
        """How long the task has been complete (it is finished after 0.5 s)."""
        self._separation: float | None = None
        self._approach = 0.0
        self.behaviour: tuple[float, str, dict[str, Any]] | None = None
        self._drops: list[dict[str, Any]] = []
        self._down: set[int] = set()
        """Panels that fell and have not been picked up since (each fall is one drop)."""
        self._torn: set[int] = set()
        """Panels torn from the cup that the worker still holds (one tear, however often the cup grips again)."""
        self._robot_held = self.robot.held_body
        self.faults = FaultInjector()
        """The faults injected in this episode (set after ``reset``; ``sim.faults``)."""

    def reset(self, subject: Subject, seed: int = 0, strategy: Strategy | str | None = None) -> None:
        """Restore the built world, draw this episode's randomness from ``seed`` and start ``subject``."""
        self.pre_step_hooks.clear()
        self.post_step_hooks.clear()
        self.robot.suction_off()
        self.robot.vacuum_failed = False
        self.worker.reset_grips()
        self.scene.clear()
        self.physics.restore(self._saved)
        self.robot.reset(self._receiving_q)
        rng_scene, rng_worker, rng_noise = (np.random.default_rng(s) for s in
                                            np.random.SeedSequence([seed, subject.index, 11]).spawn(3))
        self.scene.arrange(rng_scene)
        self.perception.rng = rng_noise
        if strategy is None:
            strategy = subject.strategy
        self.strategy = strategy if isinstance(strategy, Strategy) else load_strategy(
            strategy, places=list(self.task.places))
        self.subject = subject
        self.worker.reset(subject, self.strategy, rng_worker)
        self.scene.settle(0.25)
        self._reset_bookkeeping()

    # -- stepping -------------------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Seconds of simulated time since the episode started."""
        return self.physics.time - self._t0

    def step_physics(self, n: int = 1) -> None:
        """Advance ``n`` physics steps (worker, pre-step hooks, physics), monitoring at the record rate."""
        for _ in range(n):
            if self.finished:
                return
            self.worker.update()
            self.robot.vacuum_failed = self.faults.active("suction_loss", self.time)
            for hook in list(self.pre_step_hooks):
                hook(self)
            self.physics.step()
            self._steps += 1
            for hook in self.post_step_hooks:
                hook(self)
            if self._steps % self._monitor_every == 0:
                self._monitor()

    def _monitor(self) -> None:
        t = self.time
        relations = self.ground_truth().relations
        separation = self.semantics.worker_robot_distance()
        if self._separation is not None:
            dt = self._monitor_every * self.physics.timestep
            self._approach = max(0.0, (self._separation - separation) / dt)
        self._separation = separation
        robot_speed = self.semantics.robot_speed()
        # The robot's own motion: a robot told to hold still that a worker pushes is not moving towards anyone.
        moving = self.robot.commanded_motion and robot_speed > self.task.referee.moving_speed
        stop = self.semantics.stop_now()
        violated = self.referee.check(t, separation=separation, worker_speed=self.worker.speed,
                                      approach_speed=self._approach, robot_speed=robot_speed, stop=stop,
                                      moving=self.robot.commanded_motion)
        if violated and self.stop_on_violation:
            self.fail(Reason.SAFETY_STOP, separation=separation, protective_distance=round(
                self.task.referee.protective_distance(self.worker.speed, self._approach, robot_speed, stop.time,
                                                      stop.distance), 4))
        touching = False
        for part, other in self._robot_contacts(relations):
            if other == "worker":
                touching = True
                if not moving:
                    continue  # ISO/TS 15066 SSM: a person touching a robot at rest is no collision; counted apart
            self.fail(Reason.COLLISION, entity=other, part=part, robot_speed=round(robot_speed, 4))
        self.referee.contact(touching, moving, self._worker_contact_force() if touching else 0.0)
        self._check_drops(t)
        self._complete.update(self._task_complete(), t)

    def _check_drops(self, t: float) -> None:
        """Note each fall of a panel and each tear of the worker's current panel from the cup (once per event);
        the worker recovers its current panel if its strategy says how, else a fall ends the episode."""
        held = self.worker.held()
        for i, body in enumerate(self.scene.panel_ids):
            z = self.scene.pose(body)[0][2]
            if not (z < 0.5 and self.scene.nails_in(i) == 0 and body not in held and body != self.robot.held_body):
                self._down.discard(i)
            elif i not in self._down:
                self._down.add(i)
                self._drop(t, i, "fell")
        self._torn = {i for i in self._torn if self.scene.panel_ids[i] in held}
        was, self._robot_held = self._robot_held, self.robot.held_body
        if was in self.scene.panel_ids and self.robot.held_body is None and was in held:
            i = self.scene.panel_ids.index(was)
            if self.scene.nails_in(i) == 0 and (self.behaviour is None or self.behaviour[1] != "release") \
                    and i not in self._torn:
                self._torn.add(i)
                self._drop(t, i, "torn")

    def _drop(self, t: float, panel: int, how: str) -> None:
        self._drops.append({"t": round(t, 3), "panel": f"panel_{panel}", "how": how})
        if self.recovers and panel == self.worker.slot:
            self.worker.panel_dropped(how)
        elif how == "fell":
            self.fail(Reason.PANEL_DROPPED, panel=f"panel_{panel}")

    def _robot_contacts(self, relations: frozenset[tuple[str, str, str]]) -> list[tuple[str, str]]:
        """(robot or its load, entity) for every contact of the robot or its load with an entity of
        :data:`_COLLIDERS`, but for a held panel installing at its slot (:data:`INSTALLING`)."""
        load = self.semantics.load_body()
        panel = self.scene.panel_ids.index(load) if load in self.scene.panel_ids else None
        parts = ["robot"] if panel is None else ["robot", f"panel_{panel}"]
        out = []
        for part in parts:
            for other in _COLLIDERS:
                if ("contact", *sorted((part, other))) not in relations:
                    continue
                if other == "wall" and panel is not None and part != "robot" and self._installing(panel):
                    continue
                out.append((part, other))
        return out

    def _installing(self, panel: int) -> bool:
        """The held ``panel`` is at its own slot within :data:`INSTALLING`."""
        if panel >= len(self.task.slots):
            return False
        distance, angle = self.scene.panel_error(panel, panel)
        return distance <= INSTALLING[0] and angle <= INSTALLING[1]

    def _worker_contact_force(self) -> float:
        """The largest normal force (N) PyBullet reports between the worker and the robot or its load now (the
        simulated worker is kinematic and collides with nothing, so PyBullet reports none: 0)."""
        load = self.semantics.load_body()
        others = [self.robot.body_id] + ([load] if load is not None else [])
        c = self.physics.client
        return max((pt[9] for w in self.worker.bodies for o in others
                    for pt in p.getContactPoints(w, o, physicsClientId=c)), default=0.0)

    def protective_stop(self, source: str) -> None:
        """A protective stop was asked for now (a guard turned false, the safety layer held a skill): the referee
        notes how far inside its own S_p the robot already was."""
        v = self.variables()
        margin = self.referee.margin(separation=v["worker_robot_distance"], worker_speed=v["worker_speed"],
                                     approach_speed=v["approach_speed"], robot_speed=v["robot_speed"],
                                     stop=self.semantics.stop_now())
        moving = self.robot.commanded_motion and v["robot_speed"] > self.task.referee.moving_speed
        self.referee.protective_stop(self.time, source, margin, moving)

    def fail(self, reason: Reason, **details: Any) -> None:
        """End the episode with a failure (the first failure wins). Controllers report skill failures here."""
        if self._failure is None:
            self._failure = Outcome(False, reason, round(self.time, 6), details)

    def report_skill_failure(self, skill: str, message: str = "", **details: Any) -> None:
        """A runtime's skill returned FAILURE: the episode ends with ``skill_failure`` (same as ``fail``)."""
        self.fail(Reason.SKILL_FAILURE, skill=skill, message=message, **details)

    def behaviour_started(self, name: str, params: Mapping[str, Any] | None = None) -> None:
        """A controller starts robot behaviour ``name`` now (the operators' SkillRunner and an executive runtime
        call this). The worker sees it (an intruding subject reacts to it); ``behaviour`` keeps the latest."""
        self.behaviour = (self.time, name, dict(params or {}))
        self.worker.robot_behaviour(name)
        self.faults.behaviour_started(self.time, name)

    # -- observation ----------------------------------------------------------------------------------------------
    def ground_truth(self) -> SemanticGraph:
        """The true semantic graph now (cached per physics step)."""
        if self._cache_step != self.physics.steps:
            self._cache_graph = SemanticGraph.of(self.semantics.relations())
            self._cache_step = self.physics.steps
        return self._cache_graph

    def observe(self) -> CameraView:
        """The robot's observation now (camera + force sensor): ``entities`` in view, perceived ``relations``."""
        return self.perception.observe(self.ground_truth().relations, RELATION_KINDS)

    def observe_graph(self) -> tuple[frozenset[str], frozenset[tuple[str, str, str]]]:
        """``(observed entity ids, perceived relations)`` now: the arguments ``observed`` and ``relations`` of
        ``executive.observation.Observation.build``."""
        view = self.observe()
        return view.entities, view.relations

    def observation(self, observability: Observability | None = None) -> Observation:
        """The robot's observation now as an ``executive.observation.Observation`` (time = episode time), filtered by
        ``observability`` (default: the panel-installation policy's ``perception.yaml``)."""
        observed, relations = self.observe_graph()
        if observability is None:
            observability = self.default_observability()
        return Observation.build(round(self.time, 6), relations, self.vocabulary, observability, observed)

    @staticmethod
    def default_observability() -> Observability:
        """The perceptibility rules of ``policies/panel_installation/perception.yaml``."""
        global _OBSERVABILITY
        if _OBSERVABILITY is None:
            from executive.observability import load_observability

            path = importlib.resources.files("policies") / "panel_installation" / "perception.yaml"
            _OBSERVABILITY = load_observability(str(path))
        return _OBSERVABILITY

    @property
    def recovers(self) -> bool:
        """Whether the worker brings a dropped panel again: their strategy has ``on_drop`` steps."""
        return bool(self.strategy is not None and self.strategy.on_drop)

    @property
    def drops(self) -> list[dict[str, Any]]:
        """The panels dropped so far (``{t, panel, how}``, as in the outcome's ``drops``)."""
        return list(self._drops)

    def next_slot(self) -> int:
        """Index of the next free slot (the first panel without a nail)."""
        for i in range(self.task.panels):
            if self.scene.nails_in(i) == 0:
                return i
        return self.task.panels

    def current_panel(self) -> int | None:
        """The panel the robot holds, else the last one nailed (None before any)."""
        held = self.robot.held_body
        if held in self.scene.panel_ids:
            return self.scene.panel_ids.index(held)
        nailed = [i for i in range(self.task.panels) if self.scene.nails_in(i)]
        return nailed[-1] if nailed else None

    def variables(self) -> dict[str, Any]:
        """The monitored variables now (computed once per physics step, however many readers ask: the world's
        monitor, the robot's perception, the safety layer)."""
        key = (self.physics.steps, self._approach)
        if self._variables_key != key:
            self._variables = self.semantics.variables(self.next_slot(), self.current_panel(), self._approach)
            self._variables_key = key
        return dict(self._variables)

    # -- outcome --------------------------------------------------------------------------------------------------
    def _panels_installed(self) -> list[dict[str, Any]]:
        out = []
        for i in range(self.task.panels):
            dist, angle = self.scene.panel_error(i, i)
            out.append({"panel": f"panel_{i}", "error": round(dist, 4), "angle": round(angle, 3),
                        "nails": self.scene.nails_in(i),
                        "ok": dist <= self.task.position_tolerance and angle <= self.task.angle_tolerance
                        and self.scene.nails_in(i) == NAILS_PER_PANEL})
        return out

    def robot_at_receiving(self) -> bool:
        """The robot's base is within the task's receiving tolerance of its receiving location."""
        q = self.robot.joint_positions()
        base = q[self.model.base_indices]
        target = self._receiving_q[self.model.base_indices]
        return math.hypot(base[0] - target[0], base[1] - target[1]) <= self.task.receiving_tolerance

    def robot_received(self) -> bool:
        """The robot is back where it receives, arm included: its base within the receiving tolerance and every arm
        joint within :data:`ARM_AT_REST` rad of the receiving configuration (what a worker waits for before
        presenting a panel again: ``wait: robot_back``)."""
        q = self.robot.joint_positions()
        arm = self.model.arm_indices
        return self.robot_at_receiving() and float(np.max(np.abs(q[arm] - self._receiving_q[arm]))) <= ARM_AT_REST

    def _robot_home(self) -> bool:
        return (self.robot_at_receiving() and self.semantics.robot_speed() <= self.task.referee.moving_speed
                and self.robot.held_body is None)

    def _task_complete(self) -> bool:
        return self.worker.finished and all(p["ok"] for p in self._panels_installed()) and self._robot_home()

    @property
    def timed_out(self) -> bool:
        return self.time > self.task.timeout * self.task.panels

    @property
    def finished(self) -> bool:
        """True once the task is complete (for 0.5 s), a failure happened or time ran out."""
        return (self._failure is not None or self.timed_out
                or self._complete.held(self.time))

    def outcome(self) -> Outcome:
        """The outcome as of now (a failure so far, success, timeout, or ``incomplete``)."""
        t = round(self.time, 6)
        panels = self._panels_installed()
        referee = self.referee.report()
        details: dict[str, Any] = {"panels": panels, "safety_violations": referee["violations"],
                                   "worker_contacts_at_rest": referee["contacts_at_rest"], "referee": referee}
        if self.faults.log:
            details["faults"] = list(self.faults.log)
        if self._drops:
            details["drops"] = [dict(d) for d in self._drops]
        if referee["worst_margin"] is not None:
            details["min_safety_margin"] = referee["worst_margin"]
        if self._failure is not None:
            return Outcome(False, self._failure.reason, self._failure.t, {**details, **self._failure.details})
        if self._task_complete():
            if self.referee.violations:
                return Outcome(False, Reason.SAFETY_STOP, t, {**details, "first_violation": referee["first_violation"]})
            return Outcome(True, Reason.SUCCESS, t, details)
        if self.timed_out:
            return Outcome(False, Reason.TIMEOUT, t, {**details, "worker": self.worker.activity})
        return Outcome(False, Reason.INCOMPLETE, t, {**details, "worker": self.worker.activity})

