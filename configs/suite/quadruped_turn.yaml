# Expected outcome: the quadruped's heading ends within 10 degrees of +90 degrees, its root within 10 cm of the start.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: quadruped_turn
description: "The quadruped turns in place by 90 degrees in 3 s"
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
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
# Stiffer ground than the default 2e4 N/m: the turn's peak foot load sank a foot 10.4 mm at 2e4
# (threshold 1 cm, docs/results.md, 2026-12-21); at 3e4 the same recipe leaves 5.1 mm.
environment:
  contact: {stiffness: 3.0e4}

expect: {final_yaw_deg: 90, yaw_tolerance_deg: 10, max_distance: 0.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-5}
  - {type: root_velocity, weight: 50, velocity: [0, 0, 0], yaw_rate_deg: 32.73}   # stay put and turn 90 deg in 3 s: 90 / (3 - 0.25) deg/s after the 0.5 s start-up ramp (docs/task-format.md)
  - {type: root_height, weight: 100, height: 0.326550952}
  - {type: upright, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  # The limits and the slip as constraints (docs/optimizer.md, "Augmented objectives"): weights
  # raised over four solves, then up to 14 multiplier rounds on the torque, joint-limit and slip
  # excess (slip_limit: tangential speed of a loaded foot beyond 2.5 cm/s); contact_slip shapes
  # the stance early on. A slip schedule alone to 3e7 left 0.22 m/s and 1.12 of the torque limit
  # (docs/results.md, "The quadruped's turn with slip as a constraint").
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e5]}
  - {type: slip_limit, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e6], augmented: true}
solver: {augmented_rounds: 14}
