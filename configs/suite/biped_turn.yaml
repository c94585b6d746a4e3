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

environment:
  contact: {stiffness: 1.0e5}   # the default 2e4 N/m let a loaded foot sink past 1 cm (docs/results.md, session 14)

expect: {final_yaw_deg: 90, yaw_tolerance_deg: 10, max_distance: 0.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-6}
  # Stay put and turn 90 deg in 3 s. The 0.5 s start-up ramp alone asks 90 / (3 - 0.25) = 32.7 deg/s;
  # the biped lags its target (76.5 deg at 32.7 deg/s and weight 200), so 37 deg/s (docs/results.md).
  - {type: root_velocity, weight: 200, velocity: [0, 0, 0], yaw_rate_deg: 37}
  - {type: root_height, weight: 100, height: 0.85}
  - {type: upright, weight: 20}
  # The limits and the slip as constraints (docs/optimizer.md, "Augmented objectives"), as in
  # quadruped_turn: weights raised over four solves, then up to 14 multiplier rounds on the torque,
  # joint-limit and slip excess. Passing since the second-order correction (2026-12-22, session 19;
  # before it the same recipe left 0.053 m/s of slip).
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e5]}
  - {type: slip_limit, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e6], augmented: true}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
solver: {augmented_rounds: 14}
