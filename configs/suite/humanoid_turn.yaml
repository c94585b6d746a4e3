# Expected outcome: the 35-DOF humanoid (robots/humanoid.urdf, 64.8 kg) turns in place by 90 degrees
# (counter-clockwise) in 3 s, its heading within 10 degrees of +90 and its pelvis within 10 cm of the start.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: humanoid_turn
description: "The humanoid turns in place by 90 degrees in 3 s"
robot:
  urdf: ../../robots/humanoid.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.994197310]
    root_rpy: [0, 0, 0]
    joints: {
      L_hip_yaw: 0.0, L_hip_roll: 0.0, L_hip_pitch: -0.25, L_knee: 0.5, L_ankle_pitch: -0.25, L_ankle_roll: 0.0,
      R_hip_yaw: 0.0, R_hip_roll: 0.0, R_hip_pitch: -0.25, R_knee: 0.5, R_ankle_pitch: -0.25, R_ankle_roll: 0.0,
      waist_yaw: 0.0, waist_roll: 0.0, waist_pitch: 0.0,
      neck_yaw: 0.0, neck_pitch: 0.0,
      L_shoulder_pitch: 0.0, L_shoulder_roll: 0.15, L_shoulder_yaw: 0.0, L_elbow: -0.4, L_wrist_yaw: 0.0, L_wrist_pitch: 0.0,
      R_shoulder_pitch: 0.0, R_shoulder_roll: -0.15, R_shoulder_yaw: 0.0, R_elbow: -0.4, R_wrist_yaw: 0.0, R_wrist_pitch: 0.0
    }
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [L_foot, R_foot]

# 64.8 kg on a few spheres of one foot at a time: at the default stiffness (2e4 N/m, about m g / k
# of sinking) a loaded foot sank 17.9 mm; at 1e5 N/m 6.2 mm in the suite (docs/task-format.md,
# environment.contact; docs/results.md, session 14, "... and the humanoid's turn").
environment:
  contact: {stiffness: 1.0e5}

expect: {final_yaw_deg: 90, yaw_tolerance_deg: 10, max_distance: 0.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-4}
  - {type: root_velocity, weight: 50, velocity: [0, 0, 0], yaw_rate_deg: 32.73}   # stay put and turn 90 deg in 3 s: 90 / (3 - 0.25) deg/s after the 0.5 s start-up ramp (docs/task-format.md)
  - {type: root_height, weight: 100, height: 0.98}
  - {type: upright, weight: 20}
  - {type: nominal_pose, weight: 0.1}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  # The limits and the slip as constraints (docs/optimizer.md, "Augmented objectives"): weights
  # raised over four solves, then up to 14 multiplier rounds on the torque, joint-limit and slip
  # excess (slip_limit: tangential speed of a loaded foot beyond 2.5 cm/s); contact_slip shapes
  # the stance early on. With torque_limit 10 alone the turn slid 1.06 m/s and sank 12.2 mm.
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e5]}
  - {type: slip_limit, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e6], augmented: true}
solver: {augmented_rounds: 14}
