"""The correction loop of an experiment (``corrections:`` in the config): a failure becomes a correction, and the
corrections a better policy, round after round.

Round R (``correction_round_R``) evaluates policy ``POLICY_rR`` on the round's own subjects (ordinary episode jobs,
first attempts). Every episode of the round that failed runs again (same subject, seed, faults) with the operator
taking the robot when the executive is stuck (``sim.panel_installation.takeover``); the job writes the correction
recording to ``DIR/corrections/`` when a takeover happened. Policy ``POLICY_r(R+1)`` is then learned from the
recordings the starting merged policy was learned from plus every correction of rounds 0..R, and written to
``DIR/policies/POLICY_r(R+1).yaml``. Round 0's policy is the merged policy itself; the last round is evaluated and
not corrected.

Every job's record goes to ``DIR/episodes.jsonl`` as the runner's do: the round's episodes (kind ``episode``, set
``correction_round_R``), the correction runs (kind ``correction``, key ``correction_round_R/.../takeover``) and
each round's policy (kind ``correction_policy``, key ``corrections/policy/rR``: its states and transitions), so
``--resume`` runs only what is missing and learns nothing twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.experiment.config import Corrections
from sim.experiment.runner import Group, Runner, atomic_write_text, groups_of

CORRECTION_KIND = "correction"
"""The record kind of a failed episode run again under takeover."""
POLICY_KIND = "correction_policy"
"""The record kind of a round's policy (its file, states, transitions and what it was learned from)."""


def policy_key(round_index: int) -> str:
    """The record key of round R's policy."""
    return f"corrections/policy/r{round_index}"


def correction_key(group: Group) -> str:
    """The record key of the correction run of one episode of a round: its episode key with ``takeover`` for the
    attempt."""
    return group.key(0).rsplit("/a", 1)[0] + "/takeover"


@dataclass
class CorrectionLoop:
    """Runs the correction rounds of the runner's config on the runner's engine and results file."""

    runner: Runner

    @property
    def loop(self) -> Corrections:
        loop = self.runner.config.corrections
        assert loop is not None, "a CorrectionLoop needs a config with corrections"
        return loop

    def run(self) -> None:
        """Every round in order (each needs the policy the one before learned)."""
        runner, loop = self.runner, self.loop
        if loop.policy not in runner.policy_text:
            runner.progress.write(f"correction rounds: no policy {loop.policy} (none of its demonstrations completed "
                                  "the task); no round runs")
            return
        demonstrations = runner.merged_recordings(loop.policy)
        corrections: list[Path] = []
        for r, ev in enumerate(loop.rounds):
            runner.policy_text[loop.policy_of(r)] = self._policy(r, demonstrations, corrections)
            groups = groups_of(ev, [loop.policy_of(r)], runner.config)
            for group in groups:
                runner._schedule(group)
            runner._drain()
            if r == len(loop.rounds) - 1:
                break
            for group in groups:
                if self._failed(group) and correction_key(group) not in runner.results.records:
                    runner._enqueue(self._job(r, group), lambda j, res, g=group, r=r: self._done(r, g, j, res))
            runner._drain()
            corrections += self._recordings(r, groups)

    def _failed(self, group: Group) -> bool:
        """Whether the episode failed in a way a takeover can correct (a policy that does not compile cannot run)."""
        record = self.runner.results.records.get(group.key(0))
        return record is not None and not record.get("success") and record.get("class") != "policy_error"

    def _recordings(self, r: int, groups: list[Group]) -> list[Path]:
        """The correction recordings round r collected (in the order of its episodes)."""
        out = []
        for group in groups:
            record = self.runner.results.records.get(correction_key(group))
            path = record.get("correction") if record is not None else None
            if path and Path(path).is_file():
                out.append(Path(path))
            elif path:
                self.runner.progress.write(f"correction round {r}: {path} is gone; learned without it")
        return out

    def _job(self, r: int, group: Group) -> dict[str, Any]:
        """The episode job of ``group`` again, with the operator's takeover and a correction recording."""
        runner, loop = self.runner, self.loop
        key = correction_key(group)
        stem = key.replace("/", "__")
        return {**runner._episode_job(group, 0), "key": key, "id": key, "round": r,
                "takeover": {"operator": loop.operator, "after": loop.takeover_after},
                "correction": str(runner.folder / "corrections" / f"{stem}.jsonl"),
                "runlog": str(runner.folder / "runs" / f"{stem}.jsonl")}

    def _done(self, r: int, group: Group, job: dict[str, Any], result: dict[str, Any]) -> None:
        record = {k: v for k, v in job.items() if k not in ("policy_text", "kind", "id", "keep_runlogs")}
        self.runner.results.add({"kind": CORRECTION_KIND, **record, **result,
                                 "correction": result.get("correction")})
        if result.get("class") in ("error", "crashed", "hung"):
            self.runner.progress.write(f"correction {job['key']}: {result.get('class')}: {result.get('why', '')}")

    def _policy(self, r: int, demonstrations: list[Path], corrections: list[Path]) -> str:
        """Round r's policy text: the merged policy for round 0, else learned (once) from the demonstrations and
        the corrections so far; its record notes its states and transitions."""
        from executive.learning import learn
        from executive.policy import dump_policy, load_policy, save_policy
        from skills.registry import SkillRegistry

        runner, loop = self.runner, self.loop
        target = runner.folder / "policies" / f"{loop.policy if r == 0 else loop.policy_of(r)}.yaml"
        if r == 0:
            text = runner.policy_text[loop.policy]
            if not target.is_file():  # the merged policy's file is where the runner learned it
                atomic_write_text(target, text)
        elif policy_key(r) in runner.results.records and target.is_file():
            return target.read_text(encoding="utf-8")
        else:
            policy, _ = learn([*demonstrations, *corrections], skills=SkillRegistry())
            save_policy(policy, target)
            text = dump_policy(policy)
        if policy_key(r) not in runner.results.records:
            model = load_policy(target).models[0]
            runner.results.add({"kind": POLICY_KIND, "key": policy_key(r), "round": r, "policy": loop.policy_of(r),
                                "path": str(target), "states": len(model.states),
                                "transitions": len(model.transitions), "demonstrations": len(demonstrations),
                                "corrections": len(corrections)})
        return text

