# Default guards for the panel-installation policy (wrc-executive guard file, see docs/guards.md).
# Numbers carry units and are converted to SI; every name below is checked against the policy before a run.
version: 1

parameters:
  # Speed and separation monitoring, ISO/TS 15066:2016 clause 5.5.4 (distance terms from ISO 13855):
  #
  #   S_p = S_h + S_r + S_s + C + Z_d + Z_r            protective separation distance
  #   S_h = v_h * (T_r + T_s)    the worker keeps walking while the robot reacts and stops; v_h is the measured
  #                              speed at which the worker closes in (approach_speed), never taken below
  #                              min_human_speed (dynamic SSM; use the constant 1.6 m/s of ISO 13855 where the
  #                              worker's speed is not measured)
  #   S_r = v_r * T_r            the robot keeps moving at its current speed until it reacts
  #   T_s, S_s                   the robot's stopping time and distance NOW (variables stopping_time and
  #                              stopping_distance): its time-optimal protective stop from the measured joint state
  #                              within its stop limits (robot.yaml), S_s bounding how far its fastest point travels
  #   C                          intrusion distance: how far a body part reaches past the sensed position
  #   Z_d + Z_r                  position uncertainty of the worker (sensing) and of the robot (measurement)
  #
  # The robot may move only while the measured worker-robot distance is at least S_p.
  min_human_speed: 1.0 m/s      # floor on v_h: a worker standing still may start walking
  reaction_time: 0.1 s          # T_r: sensing + executive tick + controller latency
  intrusion_distance: 0.2 m     # C
  uncertainty: 0.1 m            # Z_d + Z_r
  min_nails: 2                  # nails that must fix a panel before the robot lets go of it

guards:
  separation:
    description: >-
      No chassis or arm motion while the worker is closer than the protective separation distance
      S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r, v_h = max(approach speed, 1.0 m/s), T_s and S_s
      the robot's current stopping time and distance.
    expr: >-
      worker_robot_distance >=
        max(approach_speed, min_human_speed) * (reaction_time + stopping_time)
        + robot_speed * reaction_time
        + stopping_distance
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
