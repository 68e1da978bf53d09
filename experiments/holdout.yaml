# yaml-language-server: $schema=../sim/experiment/experiment.schema.json
# THE HOLD-OUT of the panel task; experiments/holdout_window.yaml is its window-task half.
# It is run ONCE, after every other change: its table is reported as printed; a failure found here is explained and
# NOT fixed (a fix tuned on these episodes would make them a development set like merged, unseen, fresh and faults).
# Do not run, debug or re-run single episodes of it; do not reuse its subjects, seeds or strategies elsewhere
# (tests/sim/test_experiment_config.py fails if another experiments/*.yaml config uses them).
#
# The policy: merged from the paper's 20 demonstrations exactly as experiments/merged.yaml builds it (the same
# demonstrations section, subjects 0..9 x seeds 100, 101, and the same merged policy all20). Evaluated on
#   - one panel, the three shipped strategies (subject i uses panel_first / panel_and_gun / two_then_two by i % 3):
#     subjects 900..923, 8 each;
#   - one panel, eight strategies written for this hold-out and used nowhere else (experiments/holdout/strategies/),
#     6 new subjects each (924..971);
#   - two panels: 6 subjects on the shipped strategies (972..977), 2 subjects x 4 hold-out strategies (978, 979);
#   - four panels: 6 subjects on the shipped strategies (980..985), 2 subjects x 2 hold-out strategies (986, 987).
# 96 first-attempt episodes (140 panels) and the 20 demonstrations.
#
# Why they are untouched (by a search of experiments/*.yaml, tests/, bench/, examples/,
# docs/ and README.md, for `subjects:`, `Subject.draw(`, `Subject.intruder(`, `--subject`, `seed_start`,
# `seed_offset`, `seeds:`, `--seed` and `seed=`):
#   - subjects: the other configs use 0..629 (paper 0..33, merged 0..329, braking 100..139, unseen 400..471,
#     faults 400..629, fresh 500..580, smoke 0..5) and 1000..1999 (scale); tests and benchmarks draw subjects 0..9
#     (bench: range(--subjects 10), range(--episodes)). 900..999 is nobody's: this file uses 900..987.
#     (Subject.draw takes any index >= 0: sim/panel_installation/subject.py seeds its draw with [index, seed, 7].)
#   - seeds: the other configs' episodes (attempt k at seed + 1000 k) use 1..20999 (largest: scale's 20000..20999,
#     fresh's 9800.., faults' 8910..), tests and benchmarks small seeds (0..11, 100 + i, 8501) and drl_table1 0..999.
#     This file's evaluation seeds are 9_000_000..9_210_001, each set in its own block of 10_000.
#   - strategies: experiments/holdout/strategies/*.yaml are named by this file only (none of experiments/strategies/
#     nor the shipped ones is new to the policy's developers; the shipped ones are here because they are the
#     demonstrated ones, with new people).
# The demonstrations (subjects 0..9, seeds 100, 101) are merged.yaml's on purpose: the policy is the one reported.
#   wrc experiment experiments/holdout.yaml --check       # what it would run (this is allowed at any time)
#   wrc experiment experiments/holdout.yaml -o out/holdout  # once
name: holdout
description: THE HOLD-OUT (run once, end of issue 18) - merged policy, subjects 900..987, 8 new strategies, 1/2/4 panels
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
representative: all20
evaluations:
  # one panel, the shipped strategies (900 % 3 = 0: panel_first, panel_and_gun, two_then_two, ...)
  - {name: one_panel_shipped, policies: [all20], subjects: 900..923, seed_start: 9000000}
  # one panel, the hold-out's own strategies: one set each, 6 subjects each
  - {name: one_panel_shortcut_to_cup, policies: [all20], subjects: 924..929, seed_start: 9010000,
     strategy: holdout/strategies/shortcut_to_cup.yaml}
  - {name: one_panel_waits_by_the_gun, policies: [all20], subjects: 930..935, seed_start: 9020000,
     strategy: holdout/strategies/waits_by_the_gun.yaml}
  - {name: one_panel_inspects_first, policies: [all20], subjects: 936..941, seed_start: 9030000,
     strategy: holdout/strategies/inspects_first.yaml}
  - {name: one_panel_reloads_midway, policies: [all20], subjects: 942..947, seed_start: 9040000,
     strategy: holdout/strategies/reloads_midway.yaml}
  - {name: one_panel_backs_off_at_handover, policies: [all20], subjects: 948..953, seed_start: 9050000,
     strategy: holdout/strategies/backs_off_at_handover.yaml}
  - {name: one_panel_tack_then_release, policies: [all20], subjects: 954..959, seed_start: 9060000,
     strategy: holdout/strategies/tack_then_release.yaml}
  - {name: one_panel_break_between_panels, policies: [all20], subjects: 960..965, seed_start: 9070000,
     strategy: holdout/strategies/break_between_panels.yaml}
  - {name: one_panel_checks_after_release, policies: [all20], subjects: 966..971, seed_start: 9080000,
     strategy: holdout/strategies/checks_after_release.yaml}
  # two panels
  - {name: two_panels_shipped, policies: [all20], subjects: 972..977, seed_start: 9100000, panels: 2}
  - name: two_panels_holdout
    policies: [all20]
    subjects: 978..979
    seed_start: 9110000
    panels: 2
    strategy: [holdout/strategies/break_between_panels.yaml, holdout/strategies/waits_by_the_gun.yaml,
               holdout/strategies/shortcut_to_cup.yaml, holdout/strategies/tack_then_release.yaml]
  # four panels
  - {name: four_panels_shipped, policies: [all20], subjects: 980..985, seed_start: 9200000, panels: 4}
  - name: four_panels_holdout
    policies: [all20]
    subjects: 986..987
    seed_start: 9210000
    panels: 4
    strategy: [holdout/strategies/backs_off_at_handover.yaml, holdout/strategies/checks_after_release.yaml]
