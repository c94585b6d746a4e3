# Expected outcome: the biped climbs at least 0.90 m along the slope without sliding back.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: biped_slope
description: "The biped walks up a 15-degree slope at 0.3 m/s for 4 s"
robot:
  urdf: ../../robots/biped.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.866348353]
    root_rpy: [0, 0, 0]
    joints: {
      L_hip_yaw: 0.0, L_hip_roll: 0.0, L_hip_pitch: -0.35, L_knee: 0.7, L_ankle_pitch: -0.35, L_ankle_roll: 0.0,
      R_hip_yaw: 0.0, R_hip_roll: 0.0, R_hip_pitch: -0.35, R_knee: 0.7, R_ankle_pitch: -0.35, R_ankle_roll: 0.0
    }
horizon: {duration: 4.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [L_foot, R_foot]

environment:
  ground: {tilt_deg: 15}

expect: {min_distance: 0.87, min_height_gain: 0.233}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-6}
  - {type: root_velocity, weight: 10, velocity: [0.2898, 0, 0.0776]}
  - {type: nominal_pose, weight: 0.1}                     # posture instead of a height (the ground rises)
  - {type: upright, weight: 20}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
