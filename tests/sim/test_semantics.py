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
