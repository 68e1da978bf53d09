# yaml-language-server: $schema=../../executive/guards/guards.schema.json
# Default guards for the panel-installation policy (wrc-executive guard file, see docs/guards.md).
# Numbers carry units and are converted to SI; every name below is checked against the policy before a run.
version: 1

parameters:
  # Speed and separation monitoring, ISO/TS 15066:2016 clause 5.5.4 (distance terms from ISO 13855):
  #
  #   S_p = S_h + S_r + S_s + C + Z_d + Z_r            protective separation distance
  #   S_h = v_h * (T_r + T_s)    the worker keeps walking while the robot reacts and stops; v_h is the largest of the
  #                              worker's own measured speed (worker_speed: it does not dip when they turn), the speed
  #                              at which they close in (approach_speed) and ISO 13855's 1.6 m/s walking speed
  #   S_r = v_r * T_r            the robot keeps moving while it reacts
  #   T_s, S_s                   the robot's stopping time and distance: the world's worst-case bound of a stop within
  #                              the stop limits (robot.yaml), of the robot AND the panel on its cup
  #   C                          intrusion distance: how far a body part reaches past the sensed position
  #   Z_d + Z_r                  position uncertainty of the worker (sensing) and of the robot (measurement)
  #
  # The guard looks ahead (the task's referee.lookahead, 0.1 s) so that it turns false BEFORE the distance falls below
  # the referee's S_p (sim/referee.py), not a tick after: the robot's speed, T_s and S_s are those of a stop begun
  # that much later, the moving joints speeding up within the speed override until then (robot_speed_ahead,
  # stopping_time_ahead, stopping_distance_ahead; the look-ahead inside stopping_time_ahead lets the worker walk on
  # for it too). Each term is at least the referee's: tests/sim/test_referee.py checks that whatever this guard
  # allows, the referee allows. Near a worker the safety layer slows the robot (a speed override) so that this guard
  # keeps holding, rather than stopping it (docs/safety.md).
  min_human_speed: 1.6 m/s      # the least v_h: ISO 13855's walking speed (a worker standing still may start walking)
  reaction_time: 0.1 s          # T_r: sensing + executive tick + controller latency
  intrusion_distance: 0.2 m     # C
  uncertainty: 0.1 m            # Z_d + Z_r
  min_nails: 2                  # nails that must fix a panel before the robot lets go of it

guards:
  separation:
    description: >-
      No chassis or arm motion while the worker is closer to the robot or the panel it holds than the protective
      separation distance S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r, v_h = max(worker speed, approach
      speed, 1.6 m/s), with the robot's speed, T_s and S_s those of a stop begun a look-ahead later.
    expr: >-
      worker_robot_distance >=
        max(worker_speed, approach_speed, min_human_speed) * (reaction_time + stopping_time_ahead)
        + robot_speed_ahead * reaction_time
        + stopping_distance_ahead
        + intrusion_distance + uncertainty
  nailed_before_release:
    description: The held panel is fixed by enough nails to carry itself before the robot releases it
    expr: nails_on_held_panel >= min_nails
    check: start                # a precondition: once the cup lets go there is no held panel to count

attach:                         # every guard listed for a behaviour (or transition id) must hold
  motion: [separation]          # every skill that moves the chassis or the arm, whatever its name (Skill.moves)
  behaviours:                    # a combined behaviour (a+b) has the guards of each part too
    release: [nailed_before_release]
    detach: [nailed_before_release]
  transitions: {}
