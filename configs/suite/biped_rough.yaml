# Expected outcome: the biped covers at least 1.20 m over bumps of up to 2 cm without its body touching the ground.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: biped_rough
description: "The biped walks across rough ground for 4 s"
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
  ground: {enabled: false}
  height_map: {file: ../terrain/rough_2cm.csv, origin: [-0.5, -0.5], cell: 0.05}

expect: {min_distance: 1.20}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-6}
  - {type: root_velocity, weight: 10, velocity: [0.4, 0, 0]}
  - {type: nominal_pose, weight: 0.1}                     # posture instead of a height (the ground rises)
  - {type: upright, weight: 20}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
