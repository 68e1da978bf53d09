"""Decision time per observation: a policy of the paper's size on a four-panel scene, and a synthetic large one.

    python bench/bench_matching.py [--repeat N] [--only paper|synthetic]

Prints the median and 95th percentile time of `DecisionMaker.decide` over distinct observations (every one a new
key frame, so nothing is answered from the unchanged-observation shortcut), against the targets: paper-sized p95
0.5 ms; synthetic median 20 ms and p95 40 ms.

Beside it, the baseline: a plain scan (`tests.matching_reference.plain_scan`: Algorithm 2 on every state, with an
exhaustive typed binding searched from the observation's side) on the same observations, once each (all of them
by default; `--baseline-sample N` runs it on N, evenly spread, and says so). The matcher's candidates must equal
the baseline's on every observation compared and each of its bindings must satisfy the rule (the bench stops
otherwise); on the paper-sized policy its bindings must also be the rule's first (`reference_match`, the rule's
own depth-first search, too slow for the synthetic one). The speed-up of static matching, baseline over matcher,
is measured in the same run on the same observations (target: 10x on the synthetic policy). The matcher keeps no
results between observations here (`cache_size = 0`): every observation is matched.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.decision import DecisionMaker  # noqa: E402
from executive.esec import ESECModel, Provenance, SkillCall, State, Transition  # noqa: E402
from executive.learning import learn_model  # noqa: E402
from executive.matching import StaticMatcher  # noqa: E402
from executive.observability import Observability, PerceptibleRule  # noqa: E402
from executive.observation import Observation  # noqa: E402
from executive.recording import read_recording  # noqa: E402
from executive.world import Category, Entity, SemanticGraph, Vocabulary  # noqa: E402
from tests.demo_builder import PANEL_FIRST, RELATIONS, write_demo  # noqa: E402
from tests.matching_reference import plain_scan, reference_match, satisfies_rule  # noqa: E402

PERCEPTION = Observability((PerceptibleRule("contact"), PerceptibleRule("attached", ("robot", "panel"))))


def paper_sized_steps() -> list:
    """The panel demo with the nail gun touching the panel around each nail: about 28 states."""
    steps = []
    for step in PANEL_FIRST:
        if step[0].startswith("nail "):
            steps.append(("gun on panel", {("contact", "nail_gun", "panel_0")}, set(), None))
            steps.append(step)
            steps.append(("gun off panel", set(), {("contact", "nail_gun", "panel_0")}, None))
        else:
            steps.append(step)
    steps.insert(3, ("worker touches robot", {("contact", "robot", "worker")}, set(), None))
    steps.insert(5, ("worker steps back", set(), {("contact", "robot", "worker")}, None))
    return steps


def four_panel_observations(model_path: Path) -> tuple[Vocabulary, list[Observation]]:
    rec = read_recording(model_path)
    ents = [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
            Entity("nail_gun", Category.MOVABLE, "nail_gun")]
    ents += [Entity(f"p{i}", Category.MOVABLE, "panel") for i in range(4)]
    ents += [Entity(f"n{i}", Category.MOVABLE, "nail") for i in range(16)]
    ents += [Entity(n, Category.STATIC, n) for n in ("table", "wall", "floor")]
    vocab = Vocabulary.build(ents, RELATIONS)
    rename = {"panel_0": "p2"} | {f"nail_{i}": f"n{8 + i}" for i in range(4)}
    installed = [("contact", "p3", "table")]
    for p, first in (("p0", 0), ("p1", 4)):
        installed.append(("contact", p, "wall"))
        for n in range(first, first + 4):
            installed += [("fixed", f"n{n}", p), ("fixed", f"n{n}", "wall"), ("contact", f"n{n}", p)]
    out, last = [], None
    for f in rec.frames:
        rels = [vocab.relation(r, rename.get(a, a), rename.get(b, b)) for r, a, b in f.relations] + [
            vocab.relation(*r) for r in installed]
        obs = Observation.build(f.t, rels, vocab, PERCEPTION)
        if obs.key() != last:
            out.append(obs)
            last = obs.key()
    return vocab, out


def synthetic(n_states: int, n_entities: int, seed: int = 1) -> tuple[ESECModel, Vocabulary, list[Observation]]:
    rng = random.Random(seed)
    types = ["worker", "robot"] + [f"type{k}" for k in range(8)] + ["floor", "wall"]
    ents = [Entity("worker", Category.AGENT, "worker"), Entity("robot", Category.AGENT, "robot"),
            Entity("floor", Category.STATIC, "floor"), Entity("wall", Category.STATIC, "wall")]
    ents += [Entity(f"e{i}", Category.MOVABLE, types[2 + i % 8]) for i in range(n_entities - len(ents))]
    vocab = Vocabulary.build(ents, {"contact": "spatial", "holding": "kinematic"})
    ids = [e.id for e in ents]
    rels = {vocab.relation("contact", e, "floor") for e in ids[4:]} | {vocab.relation("contact", "worker", "floor"),
                                                                       vocab.relation("contact", "robot", "floor")}
    states, transitions, prov = {}, [], Provenance("synthetic", 0.0)
    graphs = []
    for i in range(n_states):
        a, b = rng.sample(ids[:2] + ids[4:], 2)
        r = vocab.relation(rng.choice(["contact", "holding"]) if a in ("worker", "robot") else "contact", a, b)
        rels = set(rels) ^ {r}
        graphs.append(SemanticGraph.of(rels))
        states[f"s{i}"] = State(f"s{i}", graphs[-1], f"s{i - 1}" if i else None, prov)
        if i:
            calls = (SkillCall(rng.choice(["a", "b", "c"])),) if rng.random() < 0.3 else ()
            transitions.append(Transition(f"t{i}", f"s{i - 1}", f"s{i}", calls, None, prov))
    model = ESECModel("synthetic", "t", "robot", vocab, {}, states, transitions, "s0", f"s{n_states - 1}", "synthetic")
    perception = Observability((PerceptibleRule("contact"),))
    observations = []
    for i in rng.sample(range(n_states), min(40, n_states)):
        view = set(rng.sample(ids, int(0.6 * len(ids))))
        observations.append(Observation.build(float(i), graphs[i].relations, vocab, perception, observed=view))
    return model, vocab, observations


def time_decisions(maker: DecisionMaker, observations: list[Observation], repeat: int) -> list[list[float]]:
    """Per repeat, the time of each decision (the observations in order, from a reset decision maker)."""
    times = []
    for _ in range(repeat):
        maker.reset()
        run = []
        for obs in observations:
            t0 = time.perf_counter()
            maker.decide(obs)
            run.append(time.perf_counter() - t0)
        times.append(run)
    return times


def p95(times: list[float]) -> float:
    return sorted(times)[int(0.95 * (len(times) - 1))]


def report(label: str, runs: list[list[float]], median_target_ms: float | None, p95_target_ms: float) -> None:
    """Median and p95 over every decision; and, on a second line, over each observation's best of the repeats
    (a decision the scheduler interrupted is then not counted: on a loaded machine that is a few ms now and then)."""
    target = (f"median {median_target_ms} ms, " if median_target_ms is not None else "") + f"p95 {p95_target_ms} ms"
    best = [min(run[k] for run in runs) for k in range(len(runs[0]))]
    for name, times in ((label, [t for run in runs for t in run]),
                        (f"  best of {len(runs)} per obs", best)):
        med, top = statistics.median(times) * 1e3, p95(times) * 1e3
        ok = top <= p95_target_ms and (median_target_ms is None or med <= median_target_ms)
        print(f"{name:<58} median {med:7.3f} ms   p95 {top:7.3f} ms   (target {target}: {'ok' if ok else 'OVER TARGET'})")


def against_baseline(label: str, matcher: StaticMatcher, observations: list[Observation], repeat: int,
                     speedup_target: float | None, sample: int, first_binding: bool) -> None:
    """Static matching by the matcher and by the plain scan on the same observations: the same candidates on every
    one compared, each of the matcher's bindings satisfying the rule (checked plainly) and, with ``first_binding``,
    equal to the first in the rule's order (the plain depth-first search of the rule, slower still); and the ratio
    of their median times on those observations. ``sample``: compare on that many observations, evenly spread
    (0: all)."""
    if 0 < sample < len(observations):
        step = len(observations) / sample
        chosen = [observations[int(k * step)] for k in range(sample)]
    else:
        chosen = observations
    fast: list[float] = []
    for _ in range(repeat):
        for obs in chosen:
            matcher.clear_cache()
            t0 = time.perf_counter()
            matcher.match(obs)
            fast.append(time.perf_counter() - t0)
    slow: list[float] = []
    rule_times: list[float] = []
    model, perception = matcher.model, matcher.observability
    for obs in chosen:
        t0 = time.perf_counter()
        expected = plain_scan(model, perception, obs)
        slow.append(time.perf_counter() - t0)
        results = matcher.match(obs)
        wrong = sorted(r.state for r in results if r.matched != (expected[r.state] is not None))
        if wrong:
            sys.exit(f"{label}: the matcher and the baseline differ at t={obs.t} on {', '.join(wrong[:10])}")
        bad = [r.state for r in results if r.matched and not satisfies_rule(model, perception, obs, r.state, r.binding)]
        if bad:
            sys.exit(f"{label}: at t={obs.t} the matcher's binding of {', '.join(bad[:10])} breaks the rule")
        if first_binding:
            t0 = time.perf_counter()
            rule = reference_match(model, perception, obs)
            rule_times.append(time.perf_counter() - t0)
            differ = [r.state for r in results if r.matched and dict(r.binding) != rule[r.state]]
            if differ:
                sys.exit(f"{label}: at t={obs.t} the matcher's binding of {', '.join(differ[:10])} is not the rule's first")
    ratio = statistics.median(slow) / statistics.median(fast)
    verdict = "" if speedup_target is None else f"   (target {speedup_target:g}x: {'ok' if ratio >= speedup_target else 'UNDER TARGET'})"
    which = (f"all {len(chosen)} obs" if chosen is observations else
             f"a SAMPLE of {len(chosen)} of the {len(observations)} obs, evenly spread (--baseline-sample)")
    checked = "same candidates" + (", same (first) bindings" if first_binding else ", every binding checked against the rule")
    print(f"  static match on {which}, baseline run once per obs ({sum(slow):.0f} s in all):\n"
          f"    matcher median {statistics.median(fast) * 1e3:8.3f} ms, baseline (plain scan: every state, exhaustive "
          f"typed binding) median {statistics.median(slow) * 1e3:9.3f} ms: {ratio:6.1f}x faster{verdict}\n"
          f"    {checked} on every one")
    if rule_times:
        print(f"    (the rule's own depth-first search, the first-binding check: median "
              f"{statistics.median(rule_times) * 1e3:.3f} ms, {statistics.median(rule_times) / statistics.median(fast):.1f}x "
              f"the matcher)")


def paper(repeat: int) -> None:
    """The paper-sized policy on the four-panel scene, against the baseline on every observation."""
    with tempfile.TemporaryDirectory() as tmp:
        path = write_demo(Path(tmp) / "paper.jsonl", paper_sized_steps())
        model, _ = learn_model(read_recording(path))
        _, observations = four_panel_observations(path)
    n_entities = len({e for s in model.states.values() for e in s.graph.entities})
    maker = DecisionMaker(model, PERCEPTION)
    maker.matcher.cache_size = 0  # every observation is matched (no results kept from an earlier repeat)
    report(f"paper-sized: {len(model.states)} states, {n_entities} entities, 4-panel scene "
           f"({len(observations)} obs)", time_decisions(maker, observations, repeat), None, 0.5)
    against_baseline("paper-sized", maker.matcher, observations, repeat, None, 0, True)


def large(repeat: int, states: int, baseline_sample: int) -> None:
    """The synthetic policy of ``states`` states and 50 entities, against the baseline on ``baseline_sample``
    observations (0: all)."""
    big, _, big_obs = synthetic(states, 50)
    maker = DecisionMaker(big, Observability((PerceptibleRule("contact"),)))
    maker.matcher.cache_size = 0
    report(f"synthetic: {len(big.states)} states, 50 entities ({len(big_obs)} obs)",
           time_decisions(maker, big_obs, max(1, repeat // 10)), 20.0, 40.0)
    against_baseline("synthetic", maker.matcher, big_obs, max(1, repeat // 10), 10.0, baseline_sample, False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--states", type=int, default=1000, help="states of the synthetic policy")
    parser.add_argument("--baseline-sample", type=int, default=0,
                        help="synthetic observations the baseline is run on, evenly spread (default 0: all; it takes "
                             "seconds per observation, minutes in all)")
    parser.add_argument("--only", choices=("paper", "synthetic"),
                        help="run only the paper-sized policy (seconds) or only the synthetic one (minutes)")
    args = parser.parse_args()
    if args.only != "synthetic":
        paper(args.repeat)
    if args.only != "paper":
        large(args.repeat, args.states, args.baseline_sample)


if __name__ == "__main__":
    main()
