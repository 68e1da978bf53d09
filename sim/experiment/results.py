"""The results of an experiment: the paper's table side by side, breakdowns, failure classes, files and plots.

:func:`summarise` turns the records of ``DIR/episodes.jsonl`` into a JSON-ready summary; :func:`write_results`
writes ``results.md`` (what :func:`markdown` prints), ``results.json``, ``results.csv`` (one row per episode) and
the plots. Rates come with 95% Wilson score intervals.
"""

from __future__ import annotations

import csv
import json
import math
import statistics
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from sim.experiment.classify import FAILURE_CLASSES, WAIT_REASONS
from sim.experiment.config import Config
from sim.taskplugin import TaskInfo

PAPER = {
    "states": "14–28",
    "feasible": (18, 20),
    "first_attempt_all": (16, 20),
    "first_attempt_feasible": (16, 18),
    "new_subjects": (14, 20),
}
"""Lin, Guo & Guo, section 4: states per model 14–28; 18/20 feasible policies; 16 of the 18 feasible succeeded on
the first attempt with their demonstrator; the representative policy succeeded first time with 70% of 20 new
subjects. The paper gives no count for four panels."""


PAPER_TABLE_I = {
    "groups": [(100, 98, 93, 78), (100, 97, 95, 79), (100, 98, 95, 79), (100, 96, 92, 80), (100, 97, 95, 82),
               (100, 97, 94, 75), (100, 100, 97, 79), (100, 98, 96, 85), (100, 97, 95, 80), (100, 97, 96, 79)],
    "total": (1000, 975, 948, 796),
    "pick_given_arrive": 0.972,
    "install_given_arrive": 0.816,
    "install_given_arrive_and_pick": 0.840,
}
"""The DRL paper's Table I (trials, arrive, pick, install per group of 100 randomised UGV starts) and the
conditional rates of its text (section IV)."""
STAGES = ("arrive", "pick", "install")


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The 95% Wilson score interval of a proportion (0, 0 for n = 0)."""
    if n == 0:
        return 0.0, 0.0
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def _rate(k: int, n: int) -> dict[str, Any]:
    lo, hi = wilson(k, n)
    return {"successes": k, "n": n, "rate": round(k / n, 4) if n else None, "ci95": [round(lo, 4), round(hi, 4)]}


def _fmt(rate: Mapping[str, Any]) -> tuple[str, str]:
    if not rate["n"]:
        return "0/0", "—"
    lo, hi = rate["ci95"]
    return f"{rate['successes']}/{rate['n']} ({100 * rate['rate']:.0f}%)", f"{100 * lo:.0f}–{100 * hi:.0f}%"


def _groups(episodes: Iterable[Mapping[str, Any]]) -> dict[str, list[Mapping[str, Any]]]:
    """Episodes by their attempt group (the key without its ``/aK``), attempts in order."""
    out: dict[str, list[Mapping[str, Any]]] = {}
    for r in episodes:
        out.setdefault(str(r["key"]).rsplit("/a", 1)[0], []).append(r)
    for attempts in out.values():
        attempts.sort(key=lambda r: int(r.get("attempt", 0)))
    return out


def _strategy_name(value: Any) -> str:
    return "own" if value is None else Path(str(value)).stem


def summarise(config: Config, records: Iterable[Mapping[str, Any]], representative: str | None,
              timing: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Everything the results files show, from the records of one config."""
    # Sorted by key, and sums exactly rounded: the table must not depend on the order jobs finished in
    # (a resumed run appends in another order than an uninterrupted one).
    records = sorted((r for r in records if r.get("config_hash") == config.hash),
                     key=lambda r: (str(r.get("kind")), str(r.get("key"))))
    demos = [r for r in records if r.get("kind") == "demonstration"]
    episodes = [r for r in records if r.get("kind") == "episode"]
    states = sorted(int(r["states"]) for r in demos if "states" in r)
    demo_sets = [e.name for e in config.evaluations if e.subjects is None]
    sets: dict[str, Any] = {}
    for ev in config.episode_sets():
        eps = [r for r in episodes if r.get("set") == ev.name]
        groups = _groups(eps)
        first = [g[0] for g in groups.values()]
        eventually = [g for g in groups.values() if any(r.get("success") for r in g)]
        by_strategy: dict[str, list[int]] = {}
        for r in first:
            counts = by_strategy.setdefault(_strategy_name(r.get("strategy")), [0, 0])
            counts[0] += int(bool(r.get("success")))
            counts[1] += 1
        waited_parts: dict[str, list[float]] = {}
        for r in eps:
            for reason, seconds in dict(r.get("summary", {}).get("waited", {})).items():
                waited_parts.setdefault(reason, []).append(float(seconds))
        waited = {reason: math.fsum(parts) for reason, parts in waited_parts.items()}
        times = [float(r["sim_time"]) for r in first if r.get("success") and "sim_time" in r]
        sets[ev.name] = {
            "policies": sorted({str(r["policy"]) for r in eps}),
            "first_attempt": _rate(sum(bool(r.get("success")) for r in first), len(first)),
            "eventually": _rate(len(eventually), len(groups)),
            "attempts": ev.attempts,
            "panels": ev.panels,
            "by_strategy": {k: _rate(*v) for k, v in sorted(by_strategy.items())},
            "waited_seconds": {k: round(v, 1) for k, v in sorted(waited.items())},
            "time_to_complete": ([round(min(times), 1), round(statistics.median(times), 1), round(max(times), 1)]
                                 if times else None),
            "subjects": [{"subject": r["subject"], "policy": r["policy"], "seed": r["seed"],
                          "strategy": _strategy_name(r.get("strategy")), "class": r.get("class"),
                          "success": bool(r.get("success"))}
                         for r in sorted(first, key=lambda r: (int(r["subject"]), str(r["policy"]), int(r["seed"])))],
        }
    # Feasibility and first attempts, per single-demonstration policy, over the demonstrator sets.
    per_policy: dict[str, list[Mapping[str, Any]]] = {}
    for r in episodes:
        if r.get("set") in demo_sets:
            per_policy.setdefault(str(r["policy"]), []).append(r)
    n_policies = len([d for d in config.demonstrations])
    feasible = [p for p, rs in per_policy.items() if any(r.get("success") for r in rs)]
    first_ok = [p for p, rs in per_policy.items() if any(r.get("success") and int(r.get("attempt", 0)) == 0
                                                         for r in rs)]
    classes: dict[str, int] = {}
    for r in episodes:
        if not r.get("success"):
            classes[str(r.get("class"))] = classes.get(str(r.get("class")), 0) + 1
    demo_classes: dict[str, int] = {}
    for r in demos:
        demo_classes[str(r.get("demo_outcome", r.get("class")))] = demo_classes.get(
            str(r.get("demo_outcome", r.get("class"))), 0) + 1
    rep_sets = [e.name for e in config.evaluations if e.policies == "representative"]
    table = {
        "states": [states[0], statistics.median(states), states[-1]] if states else None,
        "demonstrations_completed": _rate(sum(bool(r.get("demo_success")) for r in demos), len(demos)),
        "feasible": _rate(len(feasible), n_policies) if demo_sets else None,
        "first_attempt_all": _rate(len(first_ok), n_policies) if demo_sets else None,
        "first_attempt_feasible": _rate(len(first_ok), len(feasible)) if demo_sets else None,
        "representative": representative,
        "representative_sets": {name: sets[name]["first_attempt"] for name in rep_sets},
    }
    stage_table = _stage_table(config, sets, episodes) if any("stages" in r for r in episodes) else None
    info = _task_info(config)
    failed = [{"key": r["key"], "class": r.get("class"), "why": r.get("why", ""), "runlog": r.get("runlog")}
              for r in sorted(episodes, key=lambda r: str(r["key"])) if not r.get("success")]
    return {
        "experiment": config.name, "config": config.path, "config_hash": config.hash,
        "reference": dict(info.reference) if info is not None and info.reference is not None else None,
        "panels": info is None or "panels" in info.evaluation_keys,
        "table": table, "sets": sets, "failure_classes": dict(sorted(classes.items(), key=lambda kv: -kv[1])),
        "demonstration_outcomes": demo_classes, "failed": failed,
        "safety": {"ssm_violations": sum(int(r.get("safety_violations", 0) or 0) for r in episodes),
                   "collisions": sum(1 for r in episodes if r.get("class") == "collision"),
                   "worker_contacts_at_rest": sum(int(r.get("worker_contacts_at_rest", 0) or 0) for r in episodes),
                   "episodes_with_worker_contacts_at_rest": sum(1 for r in episodes
                                                                if r.get("worker_contacts_at_rest")),
                   "episodes_with_violations": sum(1 for r in episodes if r.get("safety_violations"))},
        "episodes": len(episodes), "demonstrations": len(demos),
        "sim_seconds": round(math.fsum(float(r.get("sim_time", 0.0) or 0.0) for r in records), 1),
        "job_wall_seconds": round(math.fsum(float(r.get("wall", 0.0) or 0.0) for r in records), 1),
        "timing": dict(timing or {}),
        **({"stage_table": stage_table} if stage_table is not None else {}),
        "oracle": oracle_sets(config, episodes),
        "referee": referee_sets(config, episodes),
        **({"corrections": correction_rounds(config, sets, records)} if config.corrections is not None else {}),
    }


def correction_rounds(config: Config, sets: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> list[Any]:
    """Per correction round (``sim.experiment.corrections``): its policy, first-attempt success, the failures run
    again under takeover and the correction recordings they gave, and the policy's states and transitions."""
    loop = config.corrections
    assert loop is not None
    policies = {int(r["round"]): r for r in records if r.get("kind") == "correction_policy"}
    out = []
    for i, ev in enumerate(loop.rounds):
        runs = [r for r in records if r.get("kind") == "correction" and r.get("set") == ev.name]
        learned = policies.get(i, {})
        out.append({"round": i, "set": ev.name, "policy": loop.policy_of(i),
                    "first_attempt": sets[ev.name]["first_attempt"], "corrected": len(runs),
                    "corrections": sum(1 for r in runs if r.get("correction")),
                    "corrected_succeeded": sum(1 for r in runs if r.get("success")),
                    "last": i == len(loop.rounds) - 1,
                    "states": learned.get("states"), "transitions": learned.get("transitions")})
    return out


def corrections_markdown(summary: Mapping[str, Any]) -> list[str]:
    """The "Correction rounds" table: success per round of the correction loop (docs/recovery.md)."""
    rounds = summary.get("corrections")
    if not rounds:
        return []
    lines = ["", "## Correction rounds (first attempts; the failures run again under the operator's takeover)", "",
             "| round | policy | states / transitions | episodes | success | 95% CI | failures run again (task done) "
             "| corrections collected |", "|---|---|---|---|---|---|---|---|"]
    for r in rounds:
        ours, ci = _fmt(r["first_attempt"])
        shape = "—" if r["states"] is None else f"{r['states']} / {r['transitions']}"
        again = "— (last round)" if r["last"] else f"{r['corrected']} ({r['corrected_succeeded']})"
        collected = "—" if r["last"] else str(r["corrections"])
        lines.append(f"| {r['round']} | {r['policy']} | {shape} | {r['first_attempt']['n']} | {ours} | {ci} | "
                     f"{again} | {collected} |")
    return lines


def _task_info(config: Config) -> TaskInfo | None:
    """What the config's task plugin says of its task file (None: no installed plugin takes it)."""
    from sim.taskplugin import plugin

    try:
        return plugin(config.scene).info(config.task)
    except ValueError:
        return None


_REFEREE_SUMS = ("violations", "violation_seconds", "contacts_moving", "contacts_at_rest", "stops", "stops_inside",
                 "stops_rest_before_intrusion", "stops_intruded")


def referee_sets(config: Config, episodes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per evaluation set, the referee's figures of all its episodes (every attempt; ``sim.referee``): sums, the
    episodes with a violation, the worst margins; a set none of whose episodes has them is left out."""
    out: dict[str, Any] = {}
    for ev in config.episode_sets():
        reports = [r["referee"] for r in episodes if r.get("set") == ev.name and r.get("referee")]
        if not reports:
            continue
        sums: dict[str, Any] = {k: round(math.fsum(float(rep.get(k) or 0) for rep in reports), 4) for k in _REFEREE_SUMS}
        margins = [rep["worst_margin"] for rep in reports if rep.get("worst_margin") is not None]
        stop_margins = [rep["worst_stop_margin"] for rep in reports if rep.get("worst_stop_margin") is not None]
        out[ev.name] = {"episodes": len(reports), **sums,
                        "episodes_with_violations": sum(1 for rep in reports if rep.get("violations")),
                        "worst_margin": min(margins) if margins else None,
                        "worst_stop_margin": min(stop_margins) if stop_margins else None,
                        "peak_contact_force": max(float(rep.get("peak_contact_force") or 0) for rep in reports)}
    return out


def _set_table(sets: Mapping[str, Any], heading: str, columns: Sequence[str],
               row: Callable[[str, Mapping[str, Any]], str]) -> list[str]:
    """A section of ``results.md``: ``## heading`` and a table of ``columns`` with one ``row`` per evaluation set of
    ``sets`` (nothing when there are none)."""
    if not sets:
        return []
    return ["", f"## {heading}", "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns),
            *(row(name, figures) for name, figures in sets.items())]


def _referee_row(name: str, r: Mapping[str, Any]) -> str:
    worst = "—" if r["worst_margin"] is None else f"{r['worst_margin']:+.3f}"
    inside = f"{r['stops_inside']:g}" + ("" if r["worst_stop_margin"] is None else f" ({r['worst_stop_margin']:+.3f})")
    return (f"| {name} | {r['episodes']} | {r['episodes_with_violations']} / {r['violations']:g} / "
            f"{r['violation_seconds']:g} | {worst} | {r['contacts_moving']:g} / {r['contacts_at_rest']:g} | "
            f"{r['stops']:g} | {inside} | {r['stops_rest_before_intrusion']:g} / {r['stops_intruded']:g} |")


def referee_markdown(summary: Mapping[str, Any]) -> list[str]:
    """The "Referee" table: per evaluation set, what the world's SSM judge saw (docs/safety.md)."""
    return _set_table(summary.get("referee") or {},
                      "Referee: speed and separation, the robot and its load (all episodes of the set)",
                      ("set", "episodes", "violations (episodes / checks / s)", "worst margin while moving (m)",
                       "contacts with a person, moving / at rest", "protective stops",
                       "of them inside S_p (worst margin, m)", "at rest before the person was within C / not"),
                      _referee_row)


def oracle_sets(config: Config, episodes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per evaluation set, the oracle summaries of all its episodes (every attempt) added up
    (``executive.oracle.merge_summaries``); a set none of whose episodes has one is left out."""
    from executive.oracle import merge_summaries

    out: dict[str, Any] = {}
    for ev in config.episode_sets():
        eps = [r for r in episodes if r.get("set") == ev.name]
        with_oracle = [r["oracle"] for r in eps if r.get("oracle")]
        if with_oracle:
            out[ev.name] = {**merge_summaries(with_oracle), "episodes_without": len(eps) - len(with_oracle)}
    return out


def _oracle_row(name: str, o: Mapping[str, Any]) -> str:
    acted, releases = o["acted_where_oracle_waits"], o["releases_where_oracle_waits"]
    waited, patience = o["waited_where_oracle_acts"], o["patience"]
    rate = f"{o['agree']}/{o['ticks']} ({100 * o['agree_rate']:.2f}%)" if o["ticks"] else "0/0"
    missing = f" (+{o['episodes_without']} without)" if o.get("episodes_without") else ""
    return (f"| {name} | {o['episodes']}{missing} | {rate} | {acted['episodes']} / {acted['ticks']} / "
            f"{acted['started']} | {releases['ticks']} / {releases['started']} | {waited['ticks']} / "
            f"{waited['seconds']:.1f} | {patience['fired']} / {patience['oracle_agreed']} |")


def oracle_markdown(summary: Mapping[str, Any]) -> list[str]:
    """The "Oracle" table: per evaluation set, how the executive's decisions compare with the decisions on the ground
    truth (docs/matching.md, "Checked against the truth")."""
    return _set_table(summary.get("oracle") or {},
                      "Oracle: decisions checked against the truth (all episodes of the set)",
                      ("set", "episodes", "ticks agreeing", "acted where the oracle waits (episodes / ticks / starts)",
                       "releases among them (ticks / starts)", "waited where the oracle acts (ticks / s)",
                       "patience fired / oracle agreed (ticks)"),
                      _oracle_row)


def _stage_table(config: Config, sets: Mapping[str, Any], episodes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Table I: per evaluation set (a group of trials) how many first attempts reached each stage; the totals with
    their rates, and the conditional rates the paper's text gives (pick | arrive, install | arrive, install | arrive
    and pick)."""
    rows = []
    totals = {"trials": 0, **{s: 0 for s in STAGES}}
    both = [0, 0]  # arrived and picked; of those, installed
    install_after_arrive = 0
    for ev in config.evaluations:
        first = [g[0] for g in _groups(r for r in episodes if r.get("set") == ev.name).values()]
        counts = {s: sum(bool(dict(r.get("stages") or {}).get(s)) for r in first) for s in STAGES}
        rows.append({"set": ev.name, "trials": len(first), **counts})
        totals["trials"] += len(first)
        for s in STAGES:
            totals[s] += counts[s]
        for r in first:
            st = dict(r.get("stages") or {})
            if st.get("arrive"):
                install_after_arrive += int(bool(st.get("install")))
                if st.get("pick"):
                    both[0] += 1
                    both[1] += int(bool(st.get("install")))
    n = totals["trials"]
    arrived = totals["arrive"]
    picked_after_arrive = sum(1 for r in episodes if int(r.get("attempt", 0)) == 0
                              and dict(r.get("stages") or {}).get("arrive") and dict(r.get("stages") or {}).get("pick"))
    return {"rows": rows, "totals": totals, "rates": {s: _rate(totals[s], n) for s in STAGES},
            "pick_given_arrive": _rate(picked_after_arrive, arrived),
            "install_given_arrive": _rate(install_after_arrive, arrived),
            "install_given_arrive_and_pick": _rate(both[1], both[0]),
            "collisions": sum(1 for r in episodes if r.get("class") == "collision")}


def _pct(rate: Mapping[str, Any]) -> str:
    """``k/n (xx.x%) [lo–hi%]`` with the 95% Wilson interval."""
    if not rate["n"]:
        return "0/0"
    lo, hi = rate["ci95"]
    return f"{rate['successes']}/{rate['n']} ({100 * rate['rate']:.1f}%) [{100 * lo:.1f}–{100 * hi:.1f}%]"


def stage_markdown(summary: Mapping[str, Any]) -> list[str]:
    """Table I side by side with the paper's (groups, totals, rates and conditional rates, 95% intervals)."""
    t = summary["stage_table"]
    paper = PAPER_TABLE_I
    lines = [f"# Experiment `{summary['experiment']}` (config hash {summary['config_hash']})", "",
             "## Table I: arrivals, pickups and installations (paper | ours)", "",
             "| group | trials | arrive | pick | install |", "|---|---|---|---|---|"]
    for i, row in enumerate(t["rows"]):
        ref = paper["groups"][i] if i < len(paper["groups"]) else None
        cells = [f"{ref[k]} \\| {row[key]}" if ref else f"— \\| {row[key]}"
                 for k, key in enumerate(("trials", *STAGES))]
        lines.append(f"| {i + 1} (`{row['set']}`) | " + " | ".join(cells) + " |")
    tot = t["totals"]
    lines.append("| total | " + " | ".join(f"{paper['total'][k]} \\| {tot[key]}"
                                          for k, key in enumerate(("trials", *STAGES))) + " |")
    lines += ["", "| rate | paper | ours (95% CI) |", "|---|---|---|"]
    for k, stage in enumerate(STAGES, start=1):
        lines.append(f"| {stage} | {100 * paper['total'][k] / paper['total'][0]:.1f}% | {_pct(t['rates'][stage])} |")
    for key, label in (("pick_given_arrive", "pick given arrive"), ("install_given_arrive", "install given arrive"),
                       ("install_given_arrive_and_pick", "install given arrive and pick")):
        lines.append(f"| {label} | {100 * paper[key]:.1f}% | {_pct(t[key])} |")
    lines.append(f"| collisions | — | {t['collisions']} |")
    return lines


def markdown(summary: Mapping[str, Any]) -> str:
    """The results as Markdown: the paper's table first."""
    t = summary["table"]
    if "stage_table" in summary:
        lines = stage_markdown(summary)
        return "\n".join(lines + _common_markdown(summary, panels=False)) + "\n"
    paper = summary.get("reference", PAPER)
    head, rule = ("| measure | paper | ours | 95% CI |", "|---|---|---|---|") if paper is not None else (
        "| measure | ours | 95% CI |", "|---|---|---|")
    lines = [f"# Experiment `{summary['experiment']}` (config hash {summary['config_hash']})", "", head, rule]

    def row(label: str, figure: str | None, ours: str, ci: str) -> None:
        start = f"| {label} | {figure} | {ours} |" if paper is not None else f"| {label} | {ours} |"
        lines.append(start + (f" {ci} |" if ci else " |"))

    if t["states"]:
        lo, med, hi = t["states"]
        row("states per learned model (min / median / max)", paper and paper["states"], f"{lo} / {med:g} / {hi}", "")
    row("demonstrations that completed the task", "—", *_fmt(t["demonstrations_completed"]))
    rows = [("feasible single-demonstration policies", "feasible"),
            ("first attempt with the demonstrator, of all policies", "first_attempt_all"),
            ("first attempt with the demonstrator, of feasible policies", "first_attempt_feasible")]
    for label, key in rows:
        if t.get(key) is not None:
            k, n = paper[key] if paper is not None else (0, 1)
            row(label, f"{k}/{n} ({100 * k / n:.0f}%)", *_fmt(t[key]))
    for name, rate in t["representative_sets"].items():
        panels = summary["sets"][name]["panels"]
        k, n = paper["new_subjects"] if paper is not None else (0, 1)
        row(f"representative policy ({t['representative'] or 'none feasible'}), set `{name}`"
            + (f", {panels} panel(s)" if summary.get("panels", True) else ""),
            f"{k}/{n} ({100 * k / n:.0f}%)" if panels == 1 else "—", *_fmt(rate))
    safety = summary["safety"]
    row("SSM violations / collisions", "—", f"{safety['ssm_violations']} / {safety['collisions']}", "")
    row("worker walked into the robot at rest (contacts / episodes)", "—",
        f"{safety['worker_contacts_at_rest']} / {safety['episodes_with_worker_contacts_at_rest']}", "")
    lines += _common_markdown(summary, panels=summary.get("panels", True))
    return "\n".join(lines) + "\n"


def _common_markdown(summary: Mapping[str, Any], panels: bool = True) -> list[str]:
    """The sections after the paper's table: evaluation sets, failure classes, waits, failures, cost (the
    panel world's strategies and subjects when ``panels``)."""
    lines = ["", "## Evaluation sets", "",
              "| set | policies | panels | first attempt | 95% CI | within attempts | time to complete (s, min / "
              "median / max) |", "|---|---|---|---|---|---|---|"]
    for name, s in summary["sets"].items():
        first, ci = _fmt(s["first_attempt"])
        eventually = _fmt(s["eventually"])[0] if s["attempts"] > 1 else "—"
        ttc = " / ".join(f"{x:g}" for x in s["time_to_complete"]) if s["time_to_complete"] else "—"
        pol = ", ".join(s["policies"]) if len(s["policies"]) <= 2 else f"{len(s['policies'])} policies"
        lines.append(f"| {name} | {pol} | {s['panels']} | {first} | {ci} | {eventually} | {ttc} |")
    if panels:
        lines += ["", "## By strategy (first attempts)", "", "| set | strategy | success | 95% CI |",
                  "|---|---|---|---|"]
        for name, s in summary["sets"].items():
            for strategy, rate in s["by_strategy"].items():
                ours, ci = _fmt(rate)
                lines.append(f"| {name} | {strategy} | {ours} | {ci} |")
    lines += ["", "## Failure classes", "", "| class | episodes |", "|---|---|"]
    for cls, count in summary["failure_classes"].items():
        lines.append(f"| {cls} | {count} |")
    if not summary["failure_classes"]:
        lines.append("| (none) | 0 |")
    lines += ["", "## Where the robot waited (seconds, all episodes of the set)", "",
              "| set | " + " | ".join(WAIT_REASONS) + " |", "|---|" + "---|" * len(WAIT_REASONS)]
    for name, s in summary["sets"].items():
        lines.append(f"| {name} | " + " | ".join(f"{s['waited_seconds'].get(r, 0.0):g}" for r in WAIT_REASONS)
                     + " |")
    lines += corrections_markdown(summary)
    lines += referee_markdown(summary)
    lines += oracle_markdown(summary)
    if panels:
        lines += ["", "## Per subject (first attempts)", "", "| set | subject | seed | policy | strategy | result |",
                  "|---|---|---|---|---|---|"]
        for name, s in summary["sets"].items():
            for row in s["subjects"]:
                lines.append(f"| {name} | {row['subject']} | {row['seed']} | {row['policy']} | {row['strategy']} | "
                             f"{row['class']} |")
    lines += ["", f"## Failed episodes ({len(summary['failed'])})", ""]
    lines += [f"- `{f['key']}` **{f['class']}**: {f['why']}" for f in summary["failed"]] or ["(none)"]
    timing = summary["timing"]
    lines += ["", "## Cost", "",
              f"{summary['demonstrations']} demonstrations and {summary['episodes']} episodes; "
              f"{summary['sim_seconds']:g} s simulated in {summary['job_wall_seconds']:g} s of job time"
              + (f"; this run: {timing['jobs']} jobs in {timing['elapsed']:.0f} s wall on {timing['engine']} "
                 f"({timing['workers']} workers), {timing['jobs_per_minute']:.1f} jobs/min" if timing.get("jobs")
                 else "; this run ran no job (everything was already done)") + "."]
    return lines


def table_text(summary: Mapping[str, Any]) -> str:
    """The paper's table, the failure classes and the oracle's table, for the terminal."""
    text = markdown(summary)
    head = text.split("\n## Evaluation sets")[0]
    classes = text.split("## Failure classes")[1].split("\n## ")[0]
    oracle = "\n".join(oracle_markdown(summary)).replace("## Oracle", "Oracle", 1)
    rounds = "\n".join(corrections_markdown(summary)).replace("## Correction rounds", "Correction rounds", 1)
    return (head.rstrip() + "\n\nFailure classes:" + classes.rstrip() + "\n" + (rounds + "\n" if rounds else "")
            + (oracle + "\n" if oracle else ""))


def write_results(folder: Path, summary: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> list[Path]:
    """Write results.md, results.json, results.csv and the plots; returns the paths written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    md = folder / "results.md"
    md.write_text(markdown(summary), encoding="utf-8")
    js = folder / "results.json"
    js.write_text(json.dumps(summary, indent=1, default=str) + "\n", encoding="utf-8")
    rows = folder / "results.csv"
    columns = ["key", "set", "policy", "subject", "seed", "attempt", "strategy", "panels", "camera", "success",
               "class", "reason", "sim_time", "wall", "safety_violations", "why", "runlog"]
    with open(rows, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for r in records:
            if r.get("kind") == "episode":
                writer.writerow({**r, "strategy": _strategy_name(r.get("strategy"))})
    written += [md, js, rows]
    from sim.experiment.plots import write_plots

    written += write_plots(folder, summary, records)
    return written


__all__ = ["FAILURE_CLASSES", "PAPER", "correction_rounds", "corrections_markdown", "markdown", "oracle_markdown", "oracle_sets", "referee_markdown", "referee_sets", "summarise", "table_text", "wilson",
           "write_results"]
