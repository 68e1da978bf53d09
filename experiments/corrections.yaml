# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# The correction loop (issue 20, "the loop in one command"): a learning curve from corrections on new subjects.
# Round 0 runs the policy merged from the paper's 20 demonstrations (subjects 0..9, seeds 100, 101: faults.yaml's
# policy) on 5 new subjects, each of whom loses the panel from the cup 2 s into the position (an injected suction
# loss); every failed episode is run again with the scripted operator taking over when the executive is stuck, and
# the next round's policy is learned from the 20 demonstrations plus every correction so far. Four rounds of 5 new
# subjects each: success after 0, 1, 2 and 3 rounds of corrections (results.md, "Correction rounds").
#   wrc experiment experiments/corrections.yaml -o out/corrections
# Subjects 700..739 and seeds 40000..40039 are nobody else's (other configs use subjects 0..629, 900..987 (the
# hold-out) and 1000..1999, seeds up to 20999 and the hold-outs' 9_000_000 and up).
name: corrections
description: >-
  the merged policy of 20 demonstrations corrected in rounds: 4 rounds of 5 new subjects with a suction loss
  during position; the failures of each round corrected by the scripted operator's takeover, then learned
task: panel_installation
limits:
  wall_seconds: 600
  idle_stop: 20.0
demonstrations:
  - subjects: 0..9
    seeds: [100, 101]
policies:
  each: false
  merged:
    all20: all
corrections:
  policy: all20
  operator: scripted
  takeover_after: 10.0
  rounds:
    - {subjects: 700..704, seed_start: 40000, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
    - {subjects: 710..714, seed_start: 40010, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
    - {subjects: 720..724, seed_start: 40020, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
    - {subjects: 730..734, seed_start: 40030, faults: [{kind: suction_loss, during: position, after: 2.0, for: 0.5}]}
