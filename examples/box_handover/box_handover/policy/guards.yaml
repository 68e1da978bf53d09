# yaml-language-server: $schema=../../../../executive/guards/guards.schema.json
# Guards of the box hand-over policy (wrc-executive guard file, see docs/guards.md).
# Speed and separation monitoring, after ISO/TS 15066 clause 5.5.4: the arm moves only while the worker is farther
# from it (and from the box it holds) than S_p = v_h (T_r + T_s) + v_r (T_r + T_s) + C + Z. v_h is the speed at which
# the worker closes in (approach_speed), v_r the arm's fastest point (arm_speed, a held box included; v_r T_s bounds
# its stopping distance), T_s a bound of the iiwa's stopping time within its stop limits (robot.yaml).
version: 1

parameters:
  reaction_time: 0.1 s          # T_r: sensing + executive tick + controller latency
  stopping_time: 0.3 s          # T_s: the iiwa from full speed to rest within its stop limits
  intrusion_distance: 0.1 m     # C: the worker's hands reach past the sensed torso
  uncertainty: 0.05 m           # Z_d + Z_r
  still: 0.01 m/s               # a presented box this slow counts as at rest

guards:
  separation:
    description: >-
      No arm motion while the worker is closer to the arm or the box it holds than the protective separation
      distance S_p = (approach_speed + arm_speed) (T_r + T_s) + C + Z.
    expr: >-
      worker_distance >= (approach_speed + arm_speed) * (reaction_time + stopping_time)
        + intrusion_distance + uncertainty
  box_still:
    description: The worker holds the presented box still before the arm reaches for it
    expr: box_speed <= still
    check: start                # a precondition of the pick

attach:
  motion: [separation]          # every skill that moves the arm (pick, install, retract)
  behaviours:
    pick: [box_still]
  transitions: {}
