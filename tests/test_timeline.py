"""The run picture's parts that a reader of a paper relies on, on synthetic run logs: the title's outcome, one
distinct colour per wait cause, the legends' entries (whole, never cut), the minimum drawn width, started against
resumed, and the stages a task reached."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from executive import timeline
from executive.runlog import RunOutcome, read_runlog

LONG_NOTE = ("every candidate is a state where another agent acts, and none has acted for longer than the "
             "demonstrations took (s16 stale)")


def write_log(path: Path, *, duration: float, outcome: dict[str, Any], notes: tuple[str, ...] = ("waiting",),
              grasp_ticks: int = 1, tick_hz: float = 10.0) -> Path:
    """A run of ``duration`` s at ``tick_hz``: the robot waits (one span per note, in turn), grasps for
    ``grasp_ticks`` ticks a third of the way in, is halted and resumed in ``position``, and the run ends with
    ``outcome``."""
    dt = 1.0 / tick_hz
    n = int(round(duration * tick_hz))
    grasp_at = n // 3
    records: list[dict[str, Any]] = [{"kind": "runlog", "format": "wrc-run/1", "task": "panel_installation",
                                      "subject": 2, "seed": 3, "tick_hz": tick_hz}]
    for i in range(n):
        t = round(i * dt, 6)
        tick: dict[str, Any] = {"kind": "tick", "t": t, "guards": {"separation": True},
                                "worker": "walking to gun" if i % 20 < 10 else "nailing corner bl"}
        if grasp_at <= i < grasp_at + grasp_ticks:
            tick.update(decision="grasp", active="grasp")
        elif grasp_at + grasp_ticks <= i < grasp_at + grasp_ticks + 6:
            halted = i < grasp_at + grasp_ticks + 3
            tick.update(decision="position", active="position", guards={"separation": not halted},
                        statuses={"wait": "RUNNING" if halted else "INVALID"})
        else:
            tick.update(decision="wait", note=notes[(i * len(notes)) // n], active=None)
        records.append(tick)
        if i == grasp_at:
            records.append({"kind": "event", "t": t, "event": "skill_started", "behaviour": "grasp", "detail": ""})
        if i == grasp_at + grasp_ticks:
            records.append({"kind": "event", "t": t, "event": "skill_started", "behaviour": "position",
                            "detail": ""})
        if i == grasp_at + grasp_ticks + 3:
            records.append({"kind": "event", "t": t, "event": "skill_resumed", "behaviour": "position",
                            "detail": ""})
    records.append({"kind": "outcome", "t": round(n * dt, 6), **outcome})
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return path


@pytest.mark.parametrize("success, reason, t, text", [
    (True, "success", 43.4, "success in 43.4 s"),
    (True, "panel installed", 3.5, "success in 3.5 s: panel installed"),
    (False, "timeout", 150.0, "failure: timeout at 150 s"),
    (False, "safety_stop", 12.3, "failure: safety stop at 12.3 s"),
    (False, "", 7.06, "failure: unknown reason at 7.1 s"),
], ids=["success", "success with its reason", "timeout", "safety stop", "no reason"])
def test_the_outcome_in_words(success: bool, reason: str, t: float, text: str) -> None:
    assert timeline.outcome_text(RunOutcome(t=t, success=success, reason=reason, line=1)) == text


@pytest.mark.parametrize("success, reason, title", [
    (True, "success", "success in 20 s"),
    (False, "timeout", "failure: timeout at 20 s"),
], ids=["success", "failure"])
def test_the_title_says_how_the_run_ended(tmp_path: Path, success: bool, reason: str, title: str) -> None:
    log = read_runlog(write_log(tmp_path / "run.jsonl", duration=20.0,
                                outcome={"success": success, "reason": reason}))
    texts = [t.get_text() for t in timeline.run_figure(log).texts]
    assert any(title in x for x in texts) and not any("success: success" in x for x in texts)


KNOWN = list(timeline.KNOWN_WAITS)


@pytest.mark.parametrize("causes", [
    ["one cause"],
    KNOWN,
    KNOWN + [f"guard g{i} false (halted)" for i in range(10)],
    [f"cause {i}" for i in range(45)] + KNOWN,
], ids=["one", "every known cause", "the palette full", "beyond the palette"])
def test_each_wait_cause_has_its_own_colour(causes: list[str]) -> None:
    colours = timeline.wait_colours(causes)
    assert set(colours) == set(causes)
    assert len(set(colours.values())) == len(causes)
    assert [c for c in colours if c in KNOWN] == [c for c in KNOWN if c in causes]  # known causes first, in order


@pytest.mark.parametrize("others", [[], ["guard separation false (halted)"], ["x", "y", "z"]],
                         ids=["alone", "with a guard", "with three others"])
def test_a_known_cause_keeps_its_colour_whatever_else_is_drawn(others: list[str]) -> None:
    cause = "no robot behaviour from the candidates"
    assert timeline.wait_colours([*others, cause])[cause] == timeline.WAIT_PALETTE[KNOWN.index(cause)]


def legend_entries(fig: Any) -> dict[str, list[str]]:
    return {leg.get_title().get_text(): [t.get_text() for t in leg.get_texts()] for leg in fig.legends}


@pytest.mark.parametrize("notes, causes", [
    ((LONG_NOTE,), ["every candidate is a state where another agent acts, and none has acted for longer than the "
                    "demonstrations took", "guard separation false (halted)"]),
    ((LONG_NOTE, LONG_NOTE.replace("s16", "s7"), "set aside as stale (no other agent acted as there): s12, s13"),
     ["every candidate is a state where another agent acts, and none has acted for longer than the "
      "demonstrations took", "set aside as stale (no other agent acted as there)",
      "guard separation false (halted)"]),
    (("wait: grasp just ended; waiting for the observation to change", "candidates map to different behaviours"),
     ["candidates map to different behaviours", "a behaviour just ended; waiting for the observation to change",
      "guard separation false (halted)"]),
], ids=["a long note", "notes naming states", "notes naming behaviours"])
def test_the_legends_name_every_behaviour_activity_and_cause_whole(tmp_path: Path, notes: tuple[str, ...],
                                                                     causes: list[str]) -> None:
    log = read_runlog(write_log(tmp_path / "run.jsonl", duration=60.0, notes=notes,
                                outcome={"success": True, "reason": "success"}))
    legends = legend_entries(timeline.run_figure(log))
    assert legends["robot behaviours (and decisions)"] == ["grasp", "position", "halted"]
    assert legends["what the worker did"] == ["walking", "nailing"]
    drawn = [" ".join(x.split()) for x in legends["why the robot waited"]]  # wrapped lines joined again
    assert sorted(drawn) == sorted(causes)
    assert not any("…" in x for entries in legends.values() for x in entries)
    assert legends[""] == ["skill started", "skill resumed"]  # the events, resumed apart from started


def test_started_and_resumed_are_drawn_apart() -> None:
    started, resumed = timeline.MARKS["skill_started"], timeline.MARKS["skill_resumed"]
    assert (started.colour, started.filled) != (resumed.colour, resumed.filled)


@pytest.mark.parametrize("duration, tick_hz, grasp_ticks", [(10.0, 10.0, 1), (150.0, 4.0, 1), (600.0, 1.0, 1),
                                                            (150.0, 4.0, 200)],
                         ids=["10 s", "150 s", "600 s", "a long grasp"])
def test_a_short_behaviour_is_drawn_at_least_the_minimum_width(tmp_path: Path, duration: float, tick_hz: float,
                                                                grasp_ticks: int) -> None:
    log = read_runlog(write_log(tmp_path / "run.jsonl", duration=duration, grasp_ticks=grasp_ticks,
                                tick_hz=tick_hz, outcome={"success": True, "reason": "success"}))
    fig = timeline.run_figure(log)
    ax = fig.axes[0]
    grasp = next(t for t in log.ticks if t.active == "grasp")
    bars = [p for p in ax.patches if abs(p.get_x() - grasp.t) < 1e-9 and abs(p.get_y() - 0.7) < 1e-9]  # robot row
    assert len(bars) == 1
    lo, hi = ax.get_xlim()
    inches = bars[0].get_width() * ax.get_position().width * fig.get_figwidth() / (hi - lo)
    assert inches >= timeline.MIN_WIDTH_IN - 1e-9
    assert bars[0].get_width() >= grasp_ticks / log.header.tick_hz - 1e-9  # never shorter than it lasted


@pytest.mark.parametrize("stage_times, labels", [
    ({"arrive": 4.5, "pick": 5.0, "install": 12.25}, ["arrive 4.5 s", "pick 5.0 s", "install 12.2 s"]),
    ({"arrive": 4.5, "pick": None, "install": None}, ["arrive 4.5 s"]),
    (None, []),
], ids=["every stage", "arrived only", "no stages"])
def test_the_stages_reached_are_marked(tmp_path: Path, stage_times: dict[str, Any] | None,
                                       labels: list[str]) -> None:
    outcome = {"success": True, "reason": "success", **({"stage_times": stage_times} if stage_times else {})}
    log = read_runlog(write_log(tmp_path / "run.jsonl", duration=20.0, outcome=outcome))
    ax = timeline.run_figure(log).axes[0]
    assert [t.get_text() for t in ax.texts if t.get_color() == timeline.STAGE_COLOUR] == labels


@pytest.mark.parametrize("known", timeline.KNOWN_WAITS)
def test_each_known_wait_is_a_note_the_executive_writes(known: str) -> None:
    import executive

    written = "".join((Path(executive.__file__).parent / name).read_text(encoding="utf-8")
                      for name in ("decision.py", "attempts.py", "leaves.py"))
    text = "just ended; waiting for the observation to change" if known == "a behaviour just ended" else known
    assert text in written, f"{known!r}: no such note in executive.decision, .attempts or .leaves"
