# Expected outcome: the biped's heading ends within 10 degrees of +90 degrees, its root within 10 cm of the start.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: biped_turn
description: "The biped turns in place by 90 degrees in 3 s"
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
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [L_foot, R_foot]

expect: {final_yaw_deg: 90, yaw_tolerance_deg: 10, max_distance: 0.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-6}
  - {type: root_velocity, weight: 50, velocity: [0, 0, 0], yaw_rate_deg: 32.73}   # stay put and turn 90 deg in 3 s: 90 / (3 - 0.25) deg/s after the 0.5 s start-up ramp (docs/task-format.md)
  - {type: root_height, weight: 100, height: 0.85}
  - {type: upright, weight: 20}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
