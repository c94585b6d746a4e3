# Expected outcome: the spider leaves the ground with all four feet (a flight phase), its root passes above 0.12 m, and it lands standing about 15 cm ahead.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.sh). Schema: docs/task-format.md.
schema_version: 1
name: spider_jump
description: "The spider jumps 15 cm forward"

robot:
  urdf: ../../robots/spider.urdf        # relative to this file
  base: floating
  initial:                           # the standing pose of robots/README.md
    root_position: [0, 0, 0.077658358]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_yaw: 0.0, FL_hip_pitch: -0.6, FL_knee: 1.7,
      FR_hip_yaw: 0.0, FR_hip_pitch: -0.6, FR_knee: 1.7,
      RL_hip_yaw: 0.0, RL_hip_pitch: -0.6, RL_knee: 1.7,
      RR_hip_yaw: 0.0, RR_hip_pitch: -0.6, RR_knee: 1.7
    }
  # no final pose: where the spider ends up is the optimizer's choice

horizon: {duration: 1.5, dt: 0.01, frames_per_span: 2}

contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]   # spheres from the feet's collision geometry

expect: {flight: true, min_apex: 0.12, final_position: [0.15, 0, 0.078], position_tolerance: 0.04}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: frame_target, weight: 1.0e5, frame: body, waypoints: [   # apex, then the landing spot
      {time: 0.6, position: [0.075, 0, 0.13]},
      {time: 1.5, position: [0.15, 0, 0.077658358]}]}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance (docs/results.md)
  - {type: torque_limit, weight: 10}                      # within the URDF effort limits
