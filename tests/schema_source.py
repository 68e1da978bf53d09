"""The JSON Schemas of the files people write, built from their loaders' own tables of keys, steps and choices
(``TOP_KEYS``, ``STEP_KEYS``, ``CONDITIONS``, ``sim.faults.KINDS``, ...): the shipped ``*.schema.json`` files are this
module's output, and tests/sim/test_schemas.py fails when they differ. After changing a loader's table::

    python -m tests.schema_source --write

Where a loader has no table (the task files' keys are read one by one), the schema is written out here and the
corpus tests (valid shipped files, invalid tests/data/invalid files) pin that the two agree.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import fields
from pathlib import Path
from typing import Any

from executive import policy as pol
from executive.guards import file as gf
from robot_models import braking as rb
from robot_models import model as rm
from sim.experiment import config as ec
from sim.faults import KINDS
from sim.panel_installation import strategy as st
from sim.panel_installation import task as pt
from sim.panel_installation.scene import NAILS_PER_PANEL
from sim.referee import RefereeTerms

Schema = dict[str, Any]
ROOT = Path(__file__).resolve().parents[1]
OUT: dict[str, Schema] = {}
"""Path (from the checkout's root) -> the schema."""

S = "https://json-schema.org/draft/2020-12/schema"
IDENT = "^[A-Za-z_][A-Za-z0-9_]*$"
num = {"type": "number"}
pos = {"type": "number", "exclusiveMinimum": 0}
nonneg = {"type": "number", "minimum": 0}
text = {"type": "string", "minLength": 1}


def vec(n: int, item: Schema | None = None) -> Schema:
    """A list of ``n`` items (numbers unless told)."""
    return {"type": "array", "items": item or num, "minItems": n, "maxItems": n}


def obj(props: Schema, required: Any = (), extra: Any = False, **kw: Any) -> Schema:
    """A mapping of ``props`` (no other keys unless ``extra``)."""
    d: Schema = {"type": "object", "properties": props}
    if required:
        d["required"] = list(required)
    if extra is not True:
        d["additionalProperties"] = extra
    d.update(kw)
    return d


def strs(**kw: Any) -> Schema:
    """A list of texts."""
    return {"type": "array", "items": {"type": "string"}, **kw}


def write(path: str, title: str, desc: str, body: Schema) -> None:
    """Add the schema of ``path`` (from the root) to :data:`OUT`."""
    OUT[path] = {"$schema": S, "title": title, "description": desc, **body}


def text_of(schema: dict[str, Any]) -> str:
    """A schema as its file holds it."""
    return json.dumps(schema, indent=2) + "\n"


# ----- guards
names = {"type": "array", "items": {"type": "string", "pattern": IDENT}}
write("executive/guards/guards.schema.json", "wrc-executive guard file",
      "Guards (conditions in units) and where they attach: docs/guards.md. `wrc guards check` checks the names "
      "against a policy; this schema checks the file's shape.",
      obj({
        "version": {"const": gf.FORMAT_VERSION, "description": "the guard file format: 1"},
        "parameters": {"type": ["object", "null"], "description": "name -> a number with a unit (0.1 s)",
                       "propertyNames": {"pattern": IDENT},
                       "additionalProperties": {"type": ["string", "number"]}},
        "predicates": {"type": ["object", "null"], "description": "predicate function name -> the relation type it tests",
                       "propertyNames": {"pattern": IDENT}, "additionalProperties": text},
        "guards": {"type": ["object", "null"], "propertyNames": {"pattern": IDENT},
                   "additionalProperties": obj({
                       "expr": {"type": ["string", "boolean"], "description": "the condition, e.g. worker_robot_distance > 1.2 m"},
                       "description": {"type": "string"},
                       "check": {"enum": list(gf.GUARD_CHECKS), "description": "always: while the behaviour runs; start: to start it"},
                   }, required=["expr"])},
        "attach": {"type": ["object", "null"], "properties": {
            "behaviours": {"type": ["object", "null"], "description": "behaviour -> guard names", "additionalProperties": names},
            "transitions": {"type": ["object", "null"], "description": "transition id -> guard names", "additionalProperties": names},
            "motion": {"oneOf": [names, {"type": "object", "propertyNames": {"enum": list(gf.MOTION_PARTS)},
                                          "additionalProperties": names}],
                       "description": "guard names for every chassis and arm motion, or moved part -> guard names"},
        }, "propertyNames": {"enum": list(gf.ATTACH_KEYS)}},
      }, required=["version", "guards"], propertyNames={"enum": list(gf.TOP_KEYS)}))

# ----- policy
triple = vec(3, {"type": "string"})
occ = {"type": "array", "items": {"type": "array", "prefixItems": [{"type": "integer", "minimum": 0}, num],
                                  "minItems": 2, "maxItems": 2}, "description": "[[recording index, t], ...]"}
relations = {"type": "array", "items": triple, "description": "[[type, entity a, entity b], ...]"}
transition = obj({
    "id": text, "from": {"type": "string"}, "to": {"type": "string"},
    "behaviour": {"type": ["string", "null"], "description": "the calls' names joined by '+'"},
    "calls": {"type": "array", "items": obj({"name": {"type": "string"}, "params": {"type": "object"}}, required=["name"])},
    "guard": {"type": ["string", "null"]},
    "provenance": obj({"recording": {"type": "string"}, "t": num}),
    "added": relations, "removed": relations,
    "dwell": {"type": "array", "items": nonneg}, "seen": occ,
}, required=["id", "from", "to"])
assert set(transition["properties"]) == pol._TRANSITION_KEYS
model = obj({
    "name": {"type": "string"}, "task": {"type": "string"}, "robot": {"type": "string", "description": "the robot's entity id"},
    "source": {"type": "string"}, "sources": strs(minItems=1), "finals": strs(minItems=1),
    "entities": {"type": "object", "additionalProperties": obj(
        {"category": {"enum": ["agent", "movable", "static"]}, "type": text}, required=["category", "type"])},
    "relations": {"type": "object", "additionalProperties": {"enum": ["spatial", "kinematic"]}},
    "variables": {"type": "object", "description": "monitored variable -> unit",
                  "additionalProperties": {"type": ["string", "number"]}},
    "initial": {"type": "string"}, "final": {"type": "string"},
    "behaviours": {"type": "array", "items": {"type": "string"}},
    "states": {"type": "object", "additionalProperties": obj({
        "parent": {"type": ["string", "null"]}, "first_seen": num, "relations": relations,
        "visits": occ, "after": strs()})},
    "transitions": {"type": "array", "items": transition},
}, required=["name", "task", "robot", "entities", "relations", "variables", "initial", "final", "states",
             "transitions"])
assert set(model["properties"]) == pol._MODEL_KEYS
write("executive/policy.schema.json", "wrc-executive policy (wrc-policy/1)",
      "Learned ESEC models, as `wrc learn` writes them: docs/policy-format.md.",
      obj({"format": {"const": pol.FORMAT}, "models": {"type": "array", "items": model, "minItems": 1}},
          required=["format", "models"]))

# ----- perception
write("executive/perception.schema.json", "wrc-executive perception file",
      "What the robot can perceive; every relation not listed is undetectable: docs/policy-format.md.",
      obj({"perceptible": {"type": "array", "items": obj(
          {"relation": {"type": "string"}, "between": vec(2, {"type": "string"})}, required=["relation"])}},
          required=["perceptible"]))

# ----- strategy
hand = {"enum": ["right", "left"]}
route = {"oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}, "minItems": 1}],
         "description": "a task place or a route of them"}
step_props = {
    "walk": route, "sidestep": route,
    "pick": obj({"object": {"enum": ["panel", "gun"]}, "hand": hand}, required=["object", "hand"]),
    "present": obj({"hand": hand}, required=["hand"]),
    "let_go": obj({"hand": hand}, required=["hand"]),
    "place": obj({"hand": hand, "on": {"const": "table"}}, required=["hand"]),
    "wait": {"enum": list(st.CONDITIONS)},
    "nail": {"type": "integer", "minimum": 1, "maximum": NAILS_PER_PANEL},
    "pause": {"type": "number", "minimum": 0, "description": "seconds"},
}
assert tuple(step_props) == st.STEP_KEYS
step = {"type": "object", "properties": step_props, "additionalProperties": False, "minProperties": 1,
        "maxProperties": 1, "description": "one step: " + ", ".join(st.STEP_KEYS)}
steps = {"type": "array", "items": {"$ref": "#/$defs/step"}}
write("sim/panel_installation/strategy.schema.json", "panel installation worker strategy",
      "A worker's step list (sim/panel_installation/strategy.py; docs/tasks.md).",
      {**obj({"name": text, "description": {"type": "string"},
               "release_after_nails": {"type": "integer", "minimum": 1, "maximum": NAILS_PER_PANEL},
               "steps": {**steps, "minItems": 1}, "finally": steps,
               "on_drop": {"type": "object", "minProperties": 1,
                           "additionalProperties": {**steps, "minItems": 1},
                           "description": "variant name -> the steps run when the panel falls"}},
              required=["name", "release_after_nails", "steps"]), "$defs": {"step": step}})

# ----- experiment
seeds = {"oneOf": [{"type": "integer"}, {"type": "array", "items": {"type": "integer"}, "minItems": 1}],
         "description": "a seed or a non-empty list of integer seeds"}
subjects = {"oneOf": [{"type": "string", "pattern": r"^\s*[0-9]+\s*\.\.\s*[0-9]+\s*$",
                       "description": "a range 'A..B' of subject indices"},
                      {"type": "integer", "minimum": 0},
                      {"type": "array", "items": {"type": "integer", "minimum": 0}, "minItems": 1}],
            "description": "a range 'A..B', a subject index or a list of indices"}
noise = obj({"miss": {"type": "number", "minimum": 0, "maximum": 1},
             "false_contact": {"type": "number", "minimum": 0, "maximum": 1}})
noise["type"] = ["object", "null"]
fault = obj({"kind": {"enum": list(KINDS)}, "during": text, "after": nonneg, "for": nonneg},
            required=["kind", "during"])
assert tuple(fault["properties"]) == ec.FAULT_KEYS
intruder = obj({"during": text, "for": nonneg, "delay": nonneg, "route": strs(minItems=1)}, required=["during"])
intruder["type"] = ["object", "null"]
assert tuple(intruder["properties"]) == ec.INTRUDER_KEYS
robot = obj({"stop_limits_scale": {"type": "number", "minimum": 1}}, required=["stop_limits_scale"])
assert tuple(robot["properties"]) == ec.ROBOT_KEYS
strategy = {"type": "string", "minLength": 1, "description": "a shipped strategy name or a strategy YAML path"}
common = {
    "strategy": {"oneOf": [strategy, {"type": "array", "items": strategy, "minItems": 1}],
                 "description": "a shipped strategy name or a strategy YAML path, or a list of them"},
    "plain": {"type": "boolean"},
    "panels": {"type": "integer", "minimum": 1, "maximum": ec.MAX_PANELS},
    "camera": {"enum": list(ec.CAMERAS)},
    "noise": noise,
    "faults": {"type": ["array", "null"], "items": fault},
    "overrides": {"type": ["object", "null"], "description": "subject parameters (the task plugin checks them)"},
}
episodes = {
    "subjects": {"oneOf": [subjects, {"const": "demonstrator"}],
                 "description": "a range 'A..B', a subject index, a list of indices, or demonstrator (each policy's own)"},
    "trials": {"type": "integer", "minimum": 1, "maximum": 100000},
    "seeds": seeds, "seed_start": {"type": "integer"}, "seed_offset": {"type": "integer"},
    "attempts": {"type": "integer", "minimum": 1, "maximum": 10},
    **common, "intruder": intruder,
    "tick_hz": {"type": "number", "minimum": 1, "maximum": 1000},
    "robot": robot,
}
evaluation = obj({"name": {"type": "string", "pattern": "^[A-Za-z0-9_-]+$"},
                  "policies": {"oneOf": [{"enum": ["each", "representative", "all"]},
                                         {"type": "array", "items": {"type": "string"}, "minItems": 1}]},
                  **episodes}, required=["name"])
assert set(evaluation["properties"]) == set(ec.EVAL_KEYS), set(evaluation["properties"]) ^ set(ec.EVAL_KEYS)
round_ = obj({k: v for k, v in episodes.items() if k in ec.ROUND_KEYS}, required=["subjects"])
assert set(round_["properties"]) == set(ec.ROUND_KEYS)
demo = obj({"subjects": subjects, "seeds": seeds, **{k: v for k, v in common.items()}},
           required=["subjects", "seeds"])
demo["properties"]["strategy"] = strategy
assert set(demo["properties"]) == set(ec.DEMO_KEYS)
def path_or(words: tuple[str, ...]) -> Schema:
    """One of ``words`` or a file path."""
    return {"anyOf": [{"enum": list(words)}, {"type": "string", "minLength": 1}],
                         "description": " or ".join(words) + " or a file path (relative to the config's folder)"}
top = obj({
    "name": {"type": "string"}, "description": {"type": ["string", "number", "boolean"]},
    "task": {"type": "string", "minLength": 1, "description": "a shipped task name (wrc tasks) or a task YAML path"},
    "guards": path_or(("shipped", "none")), "perception": path_or(("shipped",)),
    "representative": {"anyOf": [{"enum": list(ec.REPRESENTATIVE)}, {"type": "string"}],
                       "description": " or ".join(ec.REPRESENTATIVE) + " or a policy id"},
    "limits": {**obj({"wall_seconds": {"type": "number", "minimum": 1},
                      "idle_stop": {"type": ["number", "null"], "minimum": 1},
                      "keep_runlogs": {"enum": list(ec.KEEP_RUNLOGS)}}), "type": ["object", "null"]},
    "robot": robot,
    "demonstrations": {"type": "array", "items": demo, "minItems": 1},
    "policies": {**obj({"each": {"type": "boolean"},
                        "merged": {"type": ["object", "null"], "additionalProperties": {
                            "oneOf": [{"const": "all"}, {"type": "array", "items": {"type": "string"}, "minItems": 1}]}},
                        "files": {"type": ["object", "null"], "additionalProperties": {
                            "oneOf": [{"type": "string", "minLength": 1},
                                      {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}}]},
                            "description": "name -> a policy file or shipped (a team: robot -> file)"}}),
                 "type": ["object", "null"]},
    "evaluations": {"type": "array", "items": evaluation, "minItems": 1},
    "corrections": obj({"policy": {"type": "string"}, "operator": {"enum": list(ec.OPERATORS)},
                        "takeover_after": {"type": "number", "minimum": 0.1},
                        "rounds": {"type": "array", "items": round_, "minItems": 1}}, required=["policy", "rounds"]),
}, required=["name", "task"])
assert tuple(top["properties"]) == ec.TOP_KEYS
assert tuple(top["properties"]["limits"]["properties"]) == ec.LIMIT_KEYS
assert tuple(top["properties"]["corrections"]["properties"]) == ec.CORRECTION_KEYS
write("sim/experiment/experiment.schema.json", "wrc experiment config",
      "What to demonstrate, which policies to learn, what to run: docs/experiments.md.", top)

# ----- robot
limit = obj({"position": {**vec(2), "description": "[lower, upper]"}, "velocity": pos, "acceleration": pos,
             "jerk": pos, "effort": pos, "stop_acceleration": pos, "stop_jerk": pos},
            required=list(rm.LIMIT_KEYS))
assert tuple(limit["properties"]) == (*rm.LIMIT_KEYS, *rm.STOP_KEYS)
load = obj({"name": text, "mass": pos, "size": vec(3, pos), "held": {"enum": ["cup", "chassis"]}, "at": vec(3)},
           required=["name", "mass", "size", "held"])
assert tuple(load["properties"]) == rb.LOAD_KEYS
brake = obj({"fixed_base": {"type": "boolean"},
             "support_polygon": {"type": "array", "items": vec(2), "minItems": 3},
             "friction": {"type": "number", "exclusiveMinimum": 0, "maximum": 2}, "load": load,
             "cup_safety_factor": {"type": "number", "minimum": 1},
             "postures": {"type": "object", "additionalProperties": {"type": "array", "items": num}},
             "sample": obj({"random": {"type": "integer", "minimum": 0, "maximum": rb.MAX_RANDOM},
                            "seed": {"type": "integer"}})})
assert tuple(brake["properties"]) == rb.SECTION_KEYS
numbers = {"oneOf": [num, {"type": "array", "items": num, "minItems": 1}]}
robotdoc = obj({
    "name": text, "urdf": {**text, "description": "a file beside this one, or package://PACKAGE/PATH"},
    "tool_frame": text, "tool_offset": vec(3),
    "suction": obj({"holding_force": pos}, required=["holding_force"]),
    "joints": {"type": "object", "minProperties": 1, "additionalProperties": limit},
    "base_joints": {"type": "array", "items": {"type": "string"}, "oneOf": [{"maxItems": 0}, {"minItems": 3, "maxItems": 3}],
                    "description": "3 joints (x, y, yaw), or none for a fixed base"},
    "arm_joints": strs(),
    "configurations": {"type": "object", "additionalProperties": numbers,
                       "description": "name -> arm joint positions (rad)"},
    "locations": {"type": "object", "additionalProperties": vec(3), "description": "name -> [x, y, yaw] of the base"},
    "braking": brake,
    "vehicle": {"type": "object", "description": "steering kinematics of a vehicle (skills.vehicle)"},
}, required=["name", "urdf", "joints", "base_joints", "arm_joints"], extra=True)
assert set(robotdoc["properties"]) - {"vehicle"} == set(rm._READ_KEYS)
write("robot_models/robot.schema.json", "wrc robot model",
      "A robot's operating description: joints and limits, postures, places, braking (docs/robot.md). Keys not "
      "listed are kept for the skills (the model's `extra`).", robotdoc)

# ----- tasks
rng = {**vec(2), "description": "[lo, hi]"}
def rates(extra: tuple[str, ...] = ()) -> Schema:
    """The ``rates`` of a task file read by sim.taskfile.read_task."""
    props = {"physics_hz": pos, "solver_iterations": {"type": "integer", "minimum": 1}, "record_hz": pos,
             "tick_hz": pos}
    for k in extra: props[k] = pos
    return props
def common_task(scene: str, rate_props: Schema, rate_req: list[str]) -> Schema:
    """The keys every task file has (sim.taskfile.TaskFile)."""
    return {"name": text,
            "scene": {"const": scene, "description": "the task plugin that builds this world (wrc tasks)"},
            "rates": obj(rate_props, required=rate_req), "timeout": pos, "contact_tolerance": pos}


def section(props: Schema, required: list[str] | None = None) -> Schema:
    """A section of a task file: every key required unless told."""
    return obj(props, required=list(props) if required is None else required)
panel_props = {
    **common_task("panel_installation", {"physics_hz": pos, "record_hz": pos, "perception_hz": pos},
                  ["physics_hz", "record_hz", "perception_hz"]),
    "robot": text, "panels": {"type": "integer", "minimum": 1, "description": "1..the number of slots"},
    "wall": section({"front_x": num, "thickness": pos, "width": pos, "height": pos}),
    "panel": section({"size": vec(3, pos), "mass": pos, "nail_inset": pos}),
    "slots": {"type": "array", "items": vec(3), "minItems": 1},
    "table": section({"x": vec(2), "y": vec(2), "height": pos}),
    "stack_centre": vec(2),
    "nail_gun": section({"position": vec(2), "yaw": num, "size": vec(3), "mass": pos}),
    "places": {"type": "object", "additionalProperties": {**vec(3), "description": "[x, y, yaw]"},
               "required": list(pt.PLACES)},
    "tolerance": section({"position": pos, "angle": pos, "receiving": pos}),
    "referee": section({f.name: nonneg for f in fields(RefereeTerms)}),
    "camera": section({"width": pos, "height": pos, "fov": pos, "near": pos, "far": pos, "offset": vec(3),
                       "pitch": num, "mode": {"enum": ["segmentation", "frustum"]}}),
    "randomness": {"type": "object", "additionalProperties": {"oneOf": [num, rng]},
                   "required": list(pt.RANDOMNESS), "description": "name -> r (uniform in [-r, r]) or [lo, hi]"},
}
write("sim/panel_installation/task.schema.json", "panel installation task file",
      "The wall-panel installation task: scene, rates, tolerances, referee, camera, randomness (docs/tasks.md).",
      obj(panel_props, required=list(panel_props)))
win_props = {
    **common_task("window_installation", rates(), ["physics_hz", "solver_iterations", "record_hz", "tick_hz"]),
    "agents": {"type": "object", "required": ["ugv", "arm"],
               "additionalProperties": obj({"robot": text}, required=["robot"])},
    "arm": section({"base": vec(3), "configuration": text}),
    "ugv": section({"place": text, "start_x": rng, "start_y": rng, "start_yaw": rng}),
    "goal": section({"centre": vec(2), "radius": pos}),
    "window": section({"size": vec(3, pos), "mass": pos, "offset_x": rng, "offset_y": rng, "yaw": rng}),
    "wall": section({"front_x": num, "thickness": pos, "y": rng, "height": pos}),
    "opening": section({"centre_y": num, "centre_z": pos, "clearance": pos, "lip": pos}),
    "tolerance": section({"install": pos, "angle": pos, "latch": pos, "arrive_speed": pos}),
}
write("sim/window_installation/task.schema.json", "window installation task file",
      "The two-robot window installation: rates, agents, start area, goal, window, wall, opening (docs/tasks.md).",
      obj(win_props, required=list(win_props)))
box_props = {
    **common_task("box_handover", rates(), ["physics_hz", "solver_iterations", "record_hz", "tick_hz"]),
    "robot": text,
    "arm": section({"base": vec(3), "configuration": text}),
    "box": section({"size": vec(3), "mass": pos}),
    "shelf": section({"centre": vec(2), "size": vec(2), "height": pos, "place": vec(2), "tolerance": pos}),
    "handover": section({"centre": vec(3)}),
    "workspace": section({"radius": pos, "z": rng}),
    "worker": section({"start_y": num, "start_x": rng, "reach": pos, "walk_speed": rng, "present_time": rng,
                       "pause_before": rng, "pause_after": rng, "jitter": vec(3), "yaw_jitter": num}),
}
write("examples/box_handover/box_handover/task.schema.json", "box hand-over task file",
      "The example task plugin's task file (examples/box_handover/box_handover/task.py).",
      obj(box_props, required=list(box_props)))


def main(argv: list[str] | None = None) -> int:
    """``--write``: write every schema file; otherwise name those that differ from their loaders' tables."""
    parser = argparse.ArgumentParser(prog="python -m tests.schema_source", description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write the schema files")
    args = parser.parse_args(argv)
    stale = [path for path, schema in OUT.items()
             if not (ROOT / path).is_file() or (ROOT / path).read_text(encoding="utf-8") != text_of(schema)]
    for path in stale:
        if args.write:
            (ROOT / path).write_text(text_of(OUT[path]), encoding="utf-8")
        print(("wrote " if args.write else "stale: ") + path)
    return 1 if stale and not args.write else 0


if __name__ == "__main__":
    raise SystemExit(main())
