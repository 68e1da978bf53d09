"""Benchmark of the skill layer: IK (cold/warm), Ruckig calculation (arm/chassis), one skill step vs a physics step.

Run: python bench/bench_skills.py  (prints medians; targets: IK warm < 1 ms, trajectory < 50 µs, skill step < 0.1 ms)
"""
from __future__ import annotations

import statistics
import time
from typing import Callable

import numpy as np
from ruckig import InputParameter, Ruckig, Trajectory

from robot_models.model import load
from sim.panel_installation.robot import SimRobot
from sim.physics import Physics
from skills import registry
from skills.kinematics import Kinematics


def median_us(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time of fn() in µs."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e6


def main() -> None:
    model = load("mobile_manipulator")
    kin = Kinematics(model.urdf_path, model.joint_names, model.position_lower, model.position_upper)
    rng = np.random.default_rng(0)
    home = model.full_configuration("home", "receiving")
    goals = []
    for _ in range(50):
        q = home.copy()
        q[model.arm_indices] = rng.uniform([-np.pi, -1.5, -2.6, -np.pi, -np.pi, -np.pi],
                                           [np.pi, 1.5, 2.6, np.pi, np.pi, np.pi])
        goals.append((q, kin.fk(q)))
    it = iter(goals * 4)
    cold = median_us(lambda: (lambda g: kin.ik(g[1].translation, g[1].rotation, home, joints=model.arm_indices))(next(it)), 50)
    warm_goals = []
    for q, _ in goals:
        near = q.copy()
        near[model.arm_indices] += rng.normal(0, 0.02, 6)
        warm_goals.append((q, kin.fk(near)))
    it2 = iter(warm_goals * 4)
    warm = median_us(lambda: (lambda g: kin.ik(g[1].translation, g[1].rotation, g[0], joints=model.arm_indices))(next(it2)), 50)
    print(f"IK arm-only, cold start (from home)        : {cold:8.1f} µs")
    print(f"IK arm-only, warm start (2 cm/deg away)    : {warm:8.1f} µs")

    for label, idx in (("arm (6 DoF)", model.arm_indices), ("chassis (3 DoF)", model.base_indices)):
        n = len(idx)
        otg = Ruckig(n, 1 / 240)
        inp = InputParameter(n)
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = (model.velocity[idx].tolist(),
                                                               model.acceleration[idx].tolist(), model.jerk[idx].tolist())
        traj = Trajectory(n)
        def calc() -> None:
            inp.current_position = rng.uniform(-1, 1, n).tolist()
            inp.target_position = rng.uniform(-1, 1, n).tolist()
            otg.calculate(inp, traj)
        print(f"Ruckig calculate, {label:16s}        : {median_us(calc, 500):8.1f} µs")

    physics = Physics()
    robot = SimRobot(physics, model, "receiving", "receiving")
    skill = registry.make("position", model=model)
    skill.setup(robot)
    skill.start({"slot": 3})
    skill_t, phys_t = [], []
    while True:
        t0 = time.perf_counter()
        status = skill.step()
        t1 = time.perf_counter()
        if status.value != "RUNNING":
            break
        physics.step()
        t2 = time.perf_counter()
        skill_t.append(t1 - t0)
        phys_t.append(t2 - t1)
    print(f"skill step ('position', {len(skill_t)} steps, {status.value}) : {statistics.median(skill_t) * 1e6:8.1f} µs"
          f" median, {max(skill_t) * 1e6:.0f} µs max (the start with planning is excluded)")
    print(f"physics step beside it (incl. suction hook) : {statistics.median(phys_t) * 1e6:8.1f} µs")
    physics.close()


if __name__ == "__main__":
    main()
