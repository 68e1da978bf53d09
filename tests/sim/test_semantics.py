"""Relations appear and disappear as the worker and the robot act (from a recorded episode)."""

from __future__ import annotations

from pathlib import Path

from executive.recording import read_recording


def _first(frames: list, rel: tuple[str, str, str], present: bool = True, after: float = -1.0) -> float:
    for f in frames:
        if f.t > after and (rel in f.relations) == present:
            return f.t
    raise AssertionError(f"{rel} never {'appears' if present else 'disappears'} after t={after}")


def test_hand_over_creates_and_removes_holding_and_attachment(default_recording: Path) -> None:
    frames = read_recording(default_recording).frames
    holding = ("holding", "worker", "panel_0")
    attached = ("attached", "robot", "panel_0")
    t_hold = _first(frames, holding)
    t_cup = _first(frames, ("contact", "panel_0", "robot"), after=t_hold)
    t_attach = _first(frames, attached, after=t_cup)
    t_let_go = _first(frames, holding, present=False, after=t_attach)
    t_nailed = _first(frames, ("fixed", "nail_0", "panel_0"), after=t_let_go)
    t_release = _first(frames, attached, present=False, after=t_nailed)
    assert t_hold < t_cup < t_attach < t_let_go < t_nailed < t_release
    last = frames[-1].relations
    for k in range(4):
        assert ("fixed", f"nail_{k}", "panel_0") in last and ("fixed", f"nail_{k}", "wall") in last
    assert ("contact", "panel_0", "wall") in last and attached not in last and holding not in last


def test_frames_carry_the_robot_s_stop_and_s_p_uses_it(default_recording: Path) -> None:
    """``stopping_time`` (s) and ``stopping_distance`` (m) are monitored variables: 0 at rest, positive while the
    robot moves, and ``protective_distance`` is ISO/TS 15066's S_p with them and the referee's terms
    (``sim.referee.RefereeTerms``)."""
    from sim.panel_installation.task import load_task

    recording = read_recording(default_recording)
    assert recording.header.variables["stopping_time"] == "s"
    assert recording.header.variables["stopping_distance"] == "m"
    terms = load_task().referee
    moving = [f for f in recording.frames if f.variables["robot_speed"] > 0.1]
    # At rest: no speed and no stopping distance at the recorded precision (not a sample inside the jolt of the cup
    # letting go, when a joint at a standstill is still accelerating).
    resting = [f for f in recording.frames
               if f.variables["robot_speed"] == 0.0 and f.variables["stopping_distance"] == 0.0]
    assert moving and resting
    assert all(f.variables["stopping_time"] > 0.0 and f.variables["stopping_distance"] > 0.0 for f in moving)
    # (At most the time to take out a stop-limit deceleration at the stop jerk, 0.6 / 20 = 0.03 s for the chassis, for a
    # sample where a joint at a standstill is still accelerating.)
    assert all(f.variables["stopping_time"] <= 0.03 and f.variables["stopping_distance"] < 1e-3 for f in resting)
    for f in moving:
        v = f.variables
        expected = terms.protective_distance(v["worker_speed"], v["approach_speed"], v["robot_speed"],
                                             v["stopping_time"], v["stopping_distance"])
        assert abs(v["protective_distance"] - expected) < 2e-4  # each variable is rounded to 0.1 mm
