"""``wrc robot check [ROBOT ...]``: per joint group, the decelerations tipping, skidding and the suction cup allow
(:mod:`robot_models.braking`) beside the robot's stop limits; exit 1 when a stop limit exceeds a bound."""

from __future__ import annotations

import argparse
import math
from typing import Any, TextIO

SHIPPED: tuple[str, ...] = ("mobile_manipulator", "ugv", "kuka_iiwa")
"""The robots ``wrc robot check`` checks when none is named."""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``robot`` (sub-command ``check``)."""
    from executive.commands.options import command  # noqa: PLC0415 - the parser's shared pieces

    p = command(subparsers, "robot", help="robot descriptions: check the braking physics",
                example="wrc robot check mobile_manipulator")
    sub = p.add_subparsers(dest="robot_command", metavar="{check}", required=True)
    check = command(sub, "check", help="print the braking bounds (tipping, skidding, cup) beside the stop limits; "
                                       "exit 1 if a stop limit exceeds one", example="wrc robot check")
    check.add_argument("robots", nargs="*", metavar="ROBOT",
                       help=f"registered robot names or robot.yaml paths (default: {', '.join(SHIPPED)})")
    check.set_defaults(func=check_main)
    return p


def check_main(args: argparse.Namespace) -> int:
    """``wrc robot check``: 0 when every stop limit is within its bounds, 1 when one is not, 2 on a bad file."""
    import sys

    from robot_models.model import RobotModelError, load

    worst = 0
    for i, name in enumerate(args.robots or SHIPPED):
        if i:
            print()
        try:
            model = load(name, check_braking=False)
        except RobotModelError as err:
            print(f"error: {err}", file=sys.stderr)
            worst = 2
            continue
        ok = report(model, sys.stdout)
        worst = max(worst, 0 if ok else 1)
    return worst


def _fmt(value: float | None) -> str:
    if value is None:
        return "-"
    return "inf" if math.isinf(value) else f"{max(0.0, value):.3g}"


def report(model: Any, out: TextIO) -> bool:
    """Print the bounds of one robot; True when every stop limit is within them."""
    from robot_models import braking

    print(f"{model.name} ({braking.source(model.yaml_path)})", file=out)
    if model.braking is None:
        print("  no 'braking' section: nothing to check the stop limits against (not ok)", file=out)
        return False
    bm = braking.braking_model(model)
    spec = bm.spec
    com = ", ".join(f"{c:.3f}" for c in bm.robot_com)
    print(f"  mass {bm.robot_mass:.2f} kg, centre of mass ({com}) m in the {'base' if spec.fixed_base else 'chassis'} frame at {bm.reference} "
          "(URDF, Pinocchio)", file=out)
    if spec.load is not None:
        where = "on the cup" if spec.load.held else f"on the chassis at {list(spec.load.at)}"
        print(f"  load: {spec.load.name} {spec.load.mass:g} kg, {' x '.join(f'{s:g}' for s in spec.load.size)} m, "
              f"{where}", file=out)
    if spec.fixed_base:
        print("  base: fixed (bolted to the floor): cannot tip or skid", file=out)
    else:
        polygon = " ".join(f"({x:g}, {y:g})" for x, y in spec.support_polygon)
        print(f"  support polygon {polygon} m; wheel-floor friction mu {spec.friction:g}", file=out)
    if spec.load is not None and spec.load.held:
        print(f"  cup: holds {model.holding_force:g} N, safety factor {spec.cup_safety_factor:g}", file=out)
    if model.arm_joints:
        named = len(model.configurations)
        print(f"  postures: {len(bm.postures)} ({named} named configurations, {len(spec.postures)} extra, "
              f"{len(bm.postures) - named - len(spec.postures)} random, seed {spec.seed}); all joints brake at once",
              file=out)
    else:
        print("  postures: 1 (no arm); all joints brake at once", file=out)
    bounds = bm.bounds(model.stop_acceleration)
    print(f"  {'group':<5} {'joint':<17} {'stop limit':>16} {'tipping':>8} {'skidding':>8} {'cup':>8}  verdict",
          file=out)
    ok = True
    for group, idx in bounds.groups.items():
        for j in idx:
            joint = model.joint_names[j]
            unit = braking.unit(model, joint)
            values = [bounds.bound(c, joint) for c in braking.CRITERIA]
            over = [c for c, v in zip(braking.CRITERIA, values) if v is not None and v < model.stop_acceleration[j]]
            ok = ok and not over
            verdict = "ok" if not over else "EXCEEDS " + ", ".join(over)
            limit = f"{model.stop_acceleration[j]:g} {unit}"
            print(f"  {group:<5} {joint:<17} {limit:>16} {_fmt(values[0]):>8} {_fmt(values[1]):>8} "
                  f"{_fmt(values[2]):>8}  {verdict}", file=out)
    for criterion, why in bounds.not_applicable.items():
        print(f"  {criterion}: n/a ({why})", file=out)
    worst = {c: b for c, b in ((c, min((b for (cc, _), b in bounds.bounds.items() if cc == c),
                                       key=lambda b: b.scale, default=None)) for c in braking.CRITERIA) if b}
    for criterion, b in worst.items():
        print(f"  {criterion}: tightest in {b.posture} ({b.group} group: {b.why})", file=out)
    motion = bm.bounds(model.acceleration)
    scales = ", ".join(f"{c} {v:.3g}" for c, v in motion.max_scale.items())
    print(f"  stop limits as a multiple of the motion limits, at most: {scales}; an experiment's "
          f"stop_limits_scale may be up to {motion.scale:.3g}", file=out)
    print(f"  {'ok: every stop limit is within its bounds' if ok else 'NOT OK: a stop limit exceeds its bound'}",
          file=out)
    return ok
