"""Braking from physics: the largest decelerations of a protective stop that tipping, skidding and the suction cup
allow, per joint group, from the robot description (``robot.yaml``'s ``braking:`` section) and the URDF's masses.

The model (every figure is an upper bound of what a stop demands, so a bound is a lower bound of what is safe):

* **A protective stop brakes every joint at once** (a skill's ``stop()``; ``position`` moves the chassis and the arm
  together), each at up to its ``stop_acceleration``, in whichever sign is worst. The state is taken at rest
  (v = 0): what the braking itself adds, not the centripetal terms of the motion it ends (those are there whether
  the robot brakes or not).
* **Postures**: the arm's named configurations, the extra postures the section names (e.g. the arm stretched out
  forward and sideways: the longest lever arms) and ``sample.random`` postures drawn uniformly within the joint
  limits (seeded; a drawn posture whose load would be lower than its own half-diagonal above the floor is redrawn).
  The base is at the origin; base_x and base_y act in world axes at any yaw, so their decelerations are taken as a
  planar vector of any direction with length up to sqrt(stop_x^2 + stop_y^2) (both axes brake together on a
  diagonal drive).
* **The load** (``braking.load``: the heaviest the robot carries in its tasks) is a solid box on the cup (its face
  on the cup face, centred) or at a fixed place on the chassis, added to the Pinocchio model as a body.
* **Tipping**: the zero-moment point of robot + load, from Pinocchio's centroidal map (linear and angular momentum
  rate of every body, load included), stays inside the support polygon: for each edge with outward normal n and
  static margin m (distance of the COM's ground projection to the edge),
  ``-n . (z_c a_c,xy + R90 dL/M) - m a_c,z <= m g`` (the ZMP inequality multiplied by the normal force), whose left
  side is linear in the joint decelerations; for a chassis deceleration a alone it is ``a z_c / g <= m``.
* **Skidding**: the floor must supply the horizontal force M |a_c,xy| through the wheels:
  ``|a_c,xy| + mu |a_c,z| <= mu g``.
* **The cup**: gravity and the load's inertia together, the worst case of their vector sum (the deceleration
  pointing along gravity): ``safety_factor * m (|a_load| + g) <= holding_force``, a_load the load's centre
  acceleration from the joint decelerations (the Jacobian: for one revolute joint, alpha times the lever arm, the
  load's distance from its axis). The moment of the load's rotation on the cup is not counted (a few N m).
* **Per group**: each criterion is ``sum over groups D_g <= C`` (D_g: what the group's stop demands at its limits,
  the worst sign combination within the group; summed across groups, which bounds the joint worst case). The bound
  of group g is its stop limits scaled by ``s_g = (C - sum_{h != g} D_h) / D_g`` (the other group braking at its own
  stop limits meanwhile), the worst over the postures; ``max_scale`` is the largest common factor of all stop limits.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from executive.problems import shorten, unknown_key

if TYPE_CHECKING:
    from robot_models.model import RobotModel

GRAVITY = 9.81
"""m/s^2."""
CRITERIA: tuple[str, ...] = ("tipping", "skidding", "cup")
SECTION_KEYS: tuple[str, ...] = ("fixed_base", "support_polygon", "friction", "load", "cup_safety_factor",
                                 "postures", "sample")
LOAD_KEYS: tuple[str, ...] = ("name", "mass", "size", "held", "at")
SAMPLE_KEYS: tuple[str, ...] = ("random", "seed")
MAX_RANDOM = 200
"""At most this many random postures (the loader runs per episode: tens are enough)."""

Problem = Callable[[Any, Any, str], None]
"""``problem(container, key, text)``: notes a problem at the line of ``container[key]``."""


@dataclass(frozen=True)
class Load:
    """The heaviest load of the robot's tasks: a solid box ``size`` (x, y, z in the frame it is held in; z the
    thickness, its face on the cup face) of ``mass`` kg, on the cup (``held``) or at ``at`` in the chassis frame."""

    name: str
    mass: float
    size: tuple[float, float, float]
    held: bool
    at: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BrakingSpec:
    """The ``braking:`` section of a robot description."""

    fixed_base: bool
    support_polygon: tuple[tuple[float, float], ...] = ()
    """Ground contact polygon in the chassis frame (x, y), convex, counter-clockwise."""
    friction: float = 0.0
    load: Load | None = None
    cup_safety_factor: float = 2.0
    postures: tuple[tuple[str, tuple[float, ...]], ...] = ()
    random_postures: int = 0
    seed: int = 0


# ------------------------------------------------------------------------------------------------ reading


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _vector(section: Mapping[str, Any], key: str, n: int, where: str, problem: Problem) -> tuple[float, ...] | None:
    value = section[key]
    if not isinstance(value, list) or len(value) != n or not all(_number(v) for v in value):
        problem(section, key, shorten(f"key '{where}{key}' must be {n} finite numbers, got {value!r}", 300))
        return None
    return tuple(float(v) for v in value)


def _convex_ccw(points: Sequence[tuple[float, float]]) -> bool:
    """True when the polygon is strictly convex and counter-clockwise."""
    n = len(points)
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = points[i], points[(i + 1) % n], points[(i + 2) % n]
        if (bx - ax) * (cy - by) - (by - ay) * (cx - bx) <= 0:
            return False
    return True


def read_spec(section: Any, problem: Problem, *, arm_joints: int, has_base: bool,
              where: str = "braking.") -> BrakingSpec | None:
    """The ``braking:`` section checked key by key; each problem is noted (``problem``) and None returned."""
    if not isinstance(section, Mapping):
        problem(section, None, shorten(f"key '{where[:-1]}' must be a mapping, got {section!r}", 300))
        return None
    count = 0

    def bad(container: Any, key: Any, text: str) -> None:
        nonlocal count
        count += 1
        problem(container, key, text)

    for key in section:
        if key not in SECTION_KEYS:
            bad(section, key, unknown_key(key, SECTION_KEYS, f"in '{where.rstrip('.')}'", given=section))
    fixed = section.get("fixed_base", False)
    if not isinstance(fixed, bool):
        bad(section, "fixed_base", f"key '{where}fixed_base' must be true or false, got {fixed!r}")
        fixed = False
    if fixed and has_base:
        bad(section, "fixed_base", f"key '{where}fixed_base' is true but the robot has base joints")
    polygon: tuple[tuple[float, float], ...] = ()
    friction = 0.0
    if has_base:
        for key in ("support_polygon", "friction"):
            if key not in section:
                bad(section, None, f"missing key '{where}{key}' (a robot with a moving base)")
        raw = section.get("support_polygon")
        if raw is not None:
            if (not isinstance(raw, list) or len(raw) < 3 or not all(
                    isinstance(p, list) and len(p) == 2 and all(_number(v) for v in p) for p in raw)):
                bad(section, "support_polygon", shorten(f"key '{where}support_polygon' must be a list of at least 3 "
                                                        f"points [x, y], got {raw!r}", 300))
            else:
                polygon = tuple((float(p[0]), float(p[1])) for p in raw)
                if not _convex_ccw(polygon):
                    bad(section, "support_polygon", f"key '{where}support_polygon' must be a convex polygon, its "
                        "points counter-clockwise")
        if "friction" in section:
            mu = section["friction"]
            if not _number(mu) or not 0 < mu <= 2:
                bad(section, "friction", f"key '{where}friction' must be a number in (0, 2], got {mu!r}")
            else:
                friction = float(mu)
    elif not fixed:
        bad(section, None, f"key '{where}fixed_base' must be true for a robot without base joints")
    factor = section.get("cup_safety_factor", 2.0)
    if not _number(factor) or factor < 1:
        bad(section, "cup_safety_factor", f"key '{where}cup_safety_factor' must be a number >= 1, got {factor!r}")
        factor = 2.0
    load = _read_load(section, bad, where) if "load" in section else None
    postures: list[tuple[str, tuple[float, ...]]] = []
    raw_postures = section.get("postures", {})
    if not isinstance(raw_postures, Mapping):
        bad(section, "postures", shorten(f"key '{where}postures' must be a mapping of name to {arm_joints} arm "
                                         f"joint positions, got {raw_postures!r}", 300))
    else:
        for name, q in raw_postures.items():
            value = _vector(raw_postures, name, arm_joints, f"{where}postures.", bad)
            if value is not None:
                postures.append((str(name), value))
    sample = section.get("sample", {})
    random_postures, seed = 0, 0
    if not isinstance(sample, Mapping):
        bad(section, "sample", f"key '{where}sample' must be a mapping {{random: N, seed: S}}, got {sample!r}")
    else:
        for key in sample:
            if key not in SAMPLE_KEYS:
                bad(sample, key, unknown_key(key, SAMPLE_KEYS, f"in '{where}sample'", given=sample))
        n = sample.get("random", 0)
        if not isinstance(n, int) or isinstance(n, bool) or not 0 <= n <= MAX_RANDOM:
            bad(sample, "random", f"key '{where}sample.random' must be an integer in 0..{MAX_RANDOM}, got {n!r}")
        else:
            random_postures = n
        s = sample.get("seed", 0)
        if not isinstance(s, int) or isinstance(s, bool):
            bad(sample, "seed", f"key '{where}sample.seed' must be an integer, got {s!r}")
        else:
            seed = s
    if arm_joints == 0 and (postures or random_postures):
        bad(section, "postures" if postures else "sample", f"key '{where}postures' / 'sample': the robot has no "
            "arm joints to sample")
    if count:
        return None
    return BrakingSpec(fixed, polygon, friction, load, float(factor), tuple(postures), random_postures, seed)


def _read_load(section: Mapping[str, Any], bad: Problem, where: str) -> Load | None:
    data = section["load"]
    at = f"{where}load."
    if not isinstance(data, Mapping):
        bad(section, "load", shorten(f"key '{where}load' must be a mapping ({', '.join(LOAD_KEYS)}), got {data!r}",
                                     300))
        return None
    before = _Counter(bad)
    for key in data:
        if key not in LOAD_KEYS:
            before(data, key, unknown_key(key, LOAD_KEYS, f"in '{at.rstrip('.')}'", given=data))
    for key in ("name", "mass", "size", "held"):
        if key not in data:
            before(data, None, f"missing key '{at}{key}'")
    name, mass, held = data.get("name", ""), data.get("mass", 1.0), data.get("held", "cup")
    if not isinstance(name, str) or not name:
        before(data, "name", f"key '{at}name' must be a non-empty string, got {name!r}")
    if not _number(mass) or mass <= 0:
        before(data, "mass", f"key '{at}mass' must be a number > 0 (kg), got {mass!r}")
    size = _vector(data, "size", 3, at, before) if "size" in data else (0.0, 0.0, 0.0)
    if size is not None and "size" in data and min(size) <= 0:
        before(data, "size", f"key '{at}size' must be 3 lengths > 0 (m), got {list(size)}")
    if held not in ("cup", "chassis"):
        before(data, "held", f"key '{at}held' must be cup or chassis, got {held!r}")
    place = (0.0, 0.0, 0.0)
    if held == "chassis":
        if "at" not in data:
            before(data, None, f"missing key '{at}at' (where the load's centre is in the chassis frame)")
        else:
            place = _vector(data, "at", 3, at, before) or place
    elif "at" in data:
        before(data, "at", f"key '{at}at' is only for a load held on the chassis (held: chassis)")
    if before.count or size is None:
        return None
    return Load(str(name), float(mass), size, held == "cup", place)  # type: ignore[arg-type]


class _Counter:
    """A problem callback that counts what it passes on."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.count = 0

    def __call__(self, container: Any, key: Any, text: str) -> None:
        self.count += 1
        self.problem(container, key, text)


# ------------------------------------------------------------------------------------------------ the physics


@dataclass(frozen=True)
class Posture:
    """What one posture's stop demands, per unit joint deceleration (v = 0): linear maps of the full joint
    deceleration vector (model joint order), the COM and the load's centre."""

    name: str
    q: np.ndarray
    com: np.ndarray
    """(3,) centre of mass of robot + load (chassis frame, base at the origin)."""
    com_acc: np.ndarray
    """(3, n): a_c = com_acc @ qdd."""
    momentum_rate: np.ndarray
    """(3, n): dL/dt about the COM = momentum_rate @ qdd."""
    load_acc: np.ndarray | None
    """(3, n): the load centre's acceleration, or None without a load."""


@dataclass(frozen=True)
class GroupBound:
    """One criterion's bound for one joint group: its stop limits times ``scale`` (the other group braking at its
    own stop limits meanwhile), reached in ``posture``."""

    criterion: str
    group: str
    scale: float
    posture: str
    why: str
    """What is violated beyond it (for messages)."""


@dataclass(frozen=True)
class BrakingBounds:
    """The bounds of every criterion and group for a robot with given stop limits."""

    robot: str
    joint_names: tuple[str, ...]
    groups: Mapping[str, tuple[int, ...]]
    """Group name (``base``, ``arm``) -> joint indices."""
    stop_acceleration: np.ndarray
    bounds: Mapping[tuple[str, str], GroupBound]
    """(criterion, group) -> bound; a criterion that does not apply to a group is absent."""
    max_scale: Mapping[str, float]
    """Criterion -> the largest common factor of all stop limits it allows."""
    not_applicable: Mapping[str, str] = field(default_factory=dict)
    """Criterion -> why it does not apply to this robot."""

    def bound(self, criterion: str, joint: str) -> float | None:
        """The criterion's bound of one joint's stop deceleration (None: does not apply)."""
        j = self.joint_names.index(joint)
        for group, idx in self.groups.items():
            if j in idx and (criterion, group) in self.bounds:
                return max(0.0, self.bounds[criterion, group].scale) * float(self.stop_acceleration[j])
        return None

    def violations(self) -> list[tuple[str, float, float, GroupBound]]:
        """(joint, limit, bound, which) for every joint whose stop deceleration exceeds a bound, worst first."""
        out = []
        for (criterion, group), b in self.bounds.items():
            if b.scale < 1.0:
                for j in self.groups[group]:
                    limit = float(self.stop_acceleration[j])
                    out.append((self.joint_names[j], limit, max(0.0, b.scale) * limit, b))
        return sorted(out, key=lambda v: v[3].scale)

    @property
    def scale(self) -> float:
        """The largest common factor of all stop limits every criterion allows."""
        return min(self.max_scale.values(), default=math.inf)


def _box(inertia_mass: float, size: Sequence[float]) -> np.ndarray:
    x, y, z = size
    return inertia_mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


class BrakingModel:
    """A robot's masses and postures, built once (Pinocchio), from which :meth:`bounds` computes the bounds for any
    stop limits in well under a millisecond per posture. Use :func:`braking_model` (cached per process)."""

    def __init__(self, model: RobotModel) -> None:
        import pinocchio as pin

        spec = model.braking
        if spec is None:
            raise ValueError(f"{model.yaml_path}: no 'braking' section: nothing to compute the bounds from")
        self.spec = spec
        self.name = model.name
        self.joint_names = model.joint_names
        self.model = model
        pm = pin.buildModelFromUrdf(str(model.urdf_path))
        self.robot_mass = float(pin.computeTotalMass(pm))
        to_pin = []
        for j in model.joint_names:
            if not pm.existJointName(j):
                raise ValueError(f"{model.yaml_path}: joint {j!r} is not in {model.urdf_path}")
            to_pin.append(pm.joints[pm.getJointId(j)].idx_v)
        self._to_pin = np.asarray(to_pin, int)
        self.reference = "configuration home" if "home" in model.configurations else "zero posture"
        q_ref = np.zeros(len(model.joint_names))
        if "home" in model.configurations:
            q_ref[model.arm_indices] = model.configurations["home"]
        self.robot_com = np.asarray(pin.centerOfMass(pm, pm.createData(), self._pin_q_of(pm, q_ref)), float).copy()
        """The robot's own centre of mass (no load) in the reference posture, chassis frame."""
        self.load_frame: int | None = None
        load = spec.load
        if load is not None:
            if load.held:
                tool = pm.getFrameId(model.tool_frame)
                if tool >= pm.nframes:
                    raise ValueError(f"{model.yaml_path}: tool frame {model.tool_frame!r} is not in the URDF")
                frame = pm.frames[tool]
                offset = np.asarray(model.tool_offset, float) + np.array([0.0, 0.0, load.size[2] / 2.0])
                placement = frame.placement * pin.SE3(np.eye(3), offset)
            else:
                frame = pm.frames[pm.getFrameId("chassis")] if pm.existFrame("chassis") else pm.frames[0]
                placement = frame.placement * pin.SE3(np.eye(3), np.asarray(load.at, float))
            parent = frame.parentJoint if hasattr(frame, "parentJoint") else frame.parent
            pm.appendBodyToJoint(parent, pin.Inertia(load.mass, np.zeros(3), _box(load.mass, load.size)), placement)
            self.load_frame = pm.addFrame(pin.Frame("braking_load", parent, placement, pin.FrameType.OP_FRAME))
        self.pin_model = pm
        self.data = pm.createData()
        self.total_mass = float(pin.computeTotalMass(pm))
        self.postures = [self._posture(name, q) for name, q in self._sample()]

    def _full(self, arm_q: np.ndarray) -> np.ndarray:
        q = np.zeros(len(self.joint_names))
        q[self.model.arm_indices] = arm_q
        return q

    def _sample(self) -> list[tuple[str, np.ndarray]]:
        """The postures: the arm's named configurations, the section's extra postures, then seeded random ones
        (a fixed-size set; without an arm, the robot's only posture)."""
        m, spec = self.model, self.spec
        if not m.arm_joints:
            return [("as built", np.zeros(len(m.joint_names)))]
        out = [(f"configuration {n}", self._full(q)) for n, q in m.configurations.items()]
        out += [(f"posture {n}", self._full(np.asarray(q))) for n, q in spec.postures]
        rng = np.random.default_rng(spec.seed)
        idx = m.arm_indices
        lo = np.maximum(m.position_lower[idx], -math.pi)
        hi = np.minimum(m.position_upper[idx], math.pi)
        clearance = 0.5 * float(np.linalg.norm(spec.load.size)) if spec.load is not None else 0.1
        drawn = tries = 0
        while drawn < spec.random_postures and tries < 20 * spec.random_postures:
            tries += 1
            q = self._full(rng.uniform(lo, hi))
            if self._load_height(q) < clearance:
                continue  # the load (or the tool) would be in the floor: not a reachable posture
            drawn += 1
            out.append((f"random #{drawn}", q))
        return out

    def _pin_q_of(self, pm: Any, q: np.ndarray) -> np.ndarray:
        pq = np.zeros(pm.nq)
        pq[self._to_pin] = q
        return pq

    def _pin_q(self, q: np.ndarray) -> np.ndarray:
        return self._pin_q_of(self.pin_model, q)

    def _load_height(self, q: np.ndarray) -> float:
        import pinocchio as pin

        pm, data = self.pin_model, self.data
        pin.forwardKinematics(pm, data, self._pin_q(q))
        frame = self.load_frame if self.load_frame is not None else pm.getFrameId(self.model.tool_frame)
        return float(pin.updateFramePlacement(pm, data, frame).translation[2])

    def _posture(self, name: str, q: np.ndarray) -> Posture:
        import pinocchio as pin

        pm, data = self.pin_model, self.data
        pq = self._pin_q(q)
        ag = pin.computeCentroidalMap(pm, data, pq)[:, self._to_pin]  # (6, n): d(h_G)/dt = Ag qdd at v = 0
        com = pin.centerOfMass(pm, data, pq).copy()
        load_acc = None
        if self.load_frame is not None:
            jac = pin.computeFrameJacobian(pm, data, pq, self.load_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            load_acc = jac[:3, self._to_pin].copy()  # the load centre's acceleration at v = 0
        return Posture(name, q, com, ag[:3] / self.total_mass, ag[3:].copy(), load_acc)

    # -- bounds ---------------------------------------------------------------------------------------------------
    def groups(self) -> dict[str, tuple[int, ...]]:
        out = {}
        if self.model.base_joints:
            out["base"] = tuple(int(i) for i in self.model.base_indices)
        if self.model.arm_joints:
            out["arm"] = tuple(int(i) for i in self.model.arm_indices)
        return out

    def _translation(self) -> tuple[int, int] | None:
        if not self.model.base_joints:
            return None
        i = self.model.base_indices
        return int(i[0]), int(i[1])

    def _demand_linear(self, w: np.ndarray, idx: Sequence[int], limits: np.ndarray) -> float:
        """max of w . qdd over the group's deceleration box (x and y as a planar vector of any direction)."""
        tr = self._translation()
        total = 0.0
        for j in idx:
            if tr is not None and j in tr:
                continue
            total += abs(float(w[j])) * float(limits[j])
        if tr is not None and tr[0] in idx:
            total += math.hypot(w[tr[0]], w[tr[1]]) * math.hypot(limits[tr[0]], limits[tr[1]])
        return total

    def _demand_norm(self, maps: np.ndarray, idx: Sequence[int], limits: np.ndarray,
                     weights: tuple[float, float] = (1.0, 0.0)) -> float:
        """max over the group's deceleration box of ``weights[0] |a_xyz| + weights[1] |a_z|`` for ``a = maps @
        qdd`` (weights (1, 0): |a|; for skidding, only xy counts, see :meth:`_skid`). Vertex enumeration (the
        function is convex); the planar translation as a disk."""
        tr = self._translation()
        box = [j for j in idx if tr is None or j not in tr]
        radius = math.hypot(limits[tr[0]], limits[tr[1]]) if tr is not None and tr[0] in idx else 0.0
        cols = maps[:, box] * limits[box]
        worst = 0.0
        for signs in itertools.product((1.0, -1.0), repeat=len(box)):
            a = cols @ np.asarray(signs) if box else np.zeros(3)
            value = weights[0] * math.sqrt((math.hypot(a[0], a[1]) + radius) ** 2 + a[2] ** 2) \
                if weights[1] == 0.0 else math.hypot(a[0], a[1]) + radius + weights[1] * abs(a[2])
            worst = max(worst, value)
        return worst

    def bounds(self, stop_acceleration: np.ndarray) -> BrakingBounds:
        """Every criterion's bound per group for these stop decelerations (model joint order)."""
        limits = np.asarray(stop_acceleration, float)
        groups = self.groups()
        spec = self.spec
        found: dict[tuple[str, str], GroupBound] = {}
        max_scale: dict[str, float] = {}
        na: dict[str, str] = {}

        def consider(criterion: str, posture: str, capacity: float, demands: Mapping[str, float], why: str) -> None:
            total = sum(demands.values())
            max_scale[criterion] = min(max_scale.get(criterion, math.inf),
                                       capacity / total if total > 0 else math.inf)
            for g, d in demands.items():
                if d <= 0:
                    continue
                s = (capacity - (total - d)) / d
                old = found.get((criterion, g))
                if old is None or s < old.scale:
                    found[criterion, g] = GroupBound(criterion, g, s, posture, why)

        load = spec.load
        held = f" with the {load.name} ({load.mass:g} kg)" if load is not None else ""
        if spec.fixed_base:
            na["tipping"] = na["skidding"] = "fixed base (bolted to the floor: cannot tip or skid)"
        if load is None or not load.held:
            na["cup"] = "nothing held on a cup"
        for p in self.postures:
            if not spec.fixed_base:
                self._tip(p, limits, groups, consider, held)
                capacity = spec.friction * GRAVITY
                demands = {g: self._demand_norm(p.com_acc, idx, limits, (1.0, spec.friction))
                           for g, idx in groups.items()}
                consider("skidding", p.name, capacity, demands,
                         f"the wheels skid (mu {spec.friction:g}){held}")
            if load is not None and load.held and p.load_acc is not None:
                capacity = self.model.holding_force / (spec.cup_safety_factor * load.mass) - GRAVITY
                demands = {g: self._demand_norm(p.load_acc, idx, limits) for g, idx in groups.items()}
                consider("cup", p.name, capacity, demands,
                         f"inertia + gravity of the {load.name} over the cup's {self.model.holding_force:g} N / "
                         f"safety factor {spec.cup_safety_factor:g}")
        for criterion in na:
            max_scale.pop(criterion, None)
        return BrakingBounds(self.name, self.joint_names, groups, limits, found, max_scale, na)

    def _tip(self, p: Posture, limits: np.ndarray, groups: Mapping[str, tuple[int, ...]],
             consider: Callable[..., None], held: str) -> None:
        poly = np.asarray(self.spec.support_polygon, float)
        cz = float(p.com[2])
        for k in range(len(poly)):
            a, b = poly[k], poly[(k + 1) % len(poly)]
            edge = b - a
            normal = np.array([edge[1], -edge[0]]) / float(np.linalg.norm(edge))  # outward (counter-clockwise)
            margin = float(normal @ (a - p.com[:2]))
            if margin <= 0:
                consider("tipping", p.name, 0.0, {g: 1.0 for g in groups}, f"the COM is outside the support "
                         f"polygon at rest{held}")
                continue
            # -n . (cz a_xy + R90 dL / M) - margin a_z  <=  margin g, with R90 dL = (dL_y, -dL_x)
            dl = p.momentum_rate / self.total_mass
            w = -(normal[0] * (cz * p.com_acc[0] + dl[1]) + normal[1] * (cz * p.com_acc[1] - dl[0])) \
                - margin * p.com_acc[2]
            demands = {g: self._demand_linear(w, idx, limits) for g, idx in groups.items()}
            consider("tipping", p.name, margin * GRAVITY, demands,
                     f"ZMP outside the support polygon{held}")


_CACHE: dict[tuple[Any, ...], BrakingModel] = {}


def _key(model: RobotModel) -> tuple[Any, ...]:
    return (str(model.urdf_path), model.braking, model.joint_names, model.base_joints, model.arm_joints,
            model.tool_frame, model.tool_offset, model.holding_force, tuple(model.position_lower),
            tuple(model.position_upper),
            tuple((n, tuple(q)) for n, q in sorted(model.configurations.items())))


def braking_model(model: RobotModel) -> BrakingModel:
    """The robot's :class:`BrakingModel`, built once per process per robot description."""
    key = _key(model)
    cached = _CACHE.get(key)
    if cached is None:
        cached = _CACHE[key] = BrakingModel(model)
    return cached


def bounds_of(model: RobotModel, stop_acceleration: np.ndarray | None = None) -> BrakingBounds:
    """The braking bounds of a robot for its stop limits (or the given ones)."""
    return braking_model(model).bounds(model.stop_acceleration if stop_acceleration is None else stop_acceleration)


def unit(model: RobotModel, joint: str) -> str:
    """m/s^2 for a prismatic joint (the planar base's x, y), rad/s^2 for the others."""
    return "m/s^2" if joint in model.base_joints[:2] else "rad/s^2"


def describe(model: RobotModel, bounds: BrakingBounds, joint: str, limit: float, bound: float,
             which: GroupBound) -> str:
    """One violation as a sentence (the loader's message)."""
    other = [g for g in bounds.groups if g != which.group]
    meanwhile = f", the {other[0]} braking at its stop limits meanwhile" if other else ""
    return (f"{joint} stop_acceleration {limit:g} {unit(model, joint)} exceeds the {which.criterion} bound "
            f"{bound:.3g} {unit(model, joint)} ({which.why}, in {which.posture}{meanwhile})")


def source(path: Path) -> str:
    """A short name of a robot description for messages."""
    return f"{path.parent.name} {path.name}"
