# Expected outcome: the quadruped ends on the top tread (root at least 0.24 m higher than at the start).
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: quadruped_stairs
description: "The quadruped climbs three 10 cm steps"
robot:
  urdf: ../../robots/quadruped.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.326550952]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_roll: 0.0, FL_hip_pitch: 0.8, FL_knee: -1.6,
      FR_hip_roll: 0.0, FR_hip_pitch: 0.8, FR_knee: -1.6,
      RL_hip_roll: 0.0, RL_hip_pitch: 0.8, RL_knee: -1.6,
      RR_hip_roll: 0.0, RR_hip_pitch: 0.8, RR_knee: -1.6
    }
horizon: {duration: 5.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]

environment:
  stairs:
    - {start: [0.5, 0], step_height: 0.1, step_depth: 0.3, num_steps: 3}

expect: {min_height_gain: 0.240, min_distance: 1.24}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-5}
  - {type: root_velocity, weight: 10, velocity: [0.31, 0, 0]}
  - {type: nominal_pose, weight: 0.1}                     # posture instead of a height (the ground rises)
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: frame_target, weight: 100, frame: trunk, waypoints: [{time: 5.0, position: [1.550, 0, 0.626551]}]}   # on the top tread
