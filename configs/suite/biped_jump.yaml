# Expected outcome: the biped leaves the ground with every foot, its root passes above 0.922 m, and it lands standing about 20 cm ahead.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: biped_jump
description: "The biped jumps 20 cm forward"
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
horizon: {duration: 1.5, dt: 0.01, frames_per_span: 2}
contacts:
  links: [L_foot, R_foot]

expect: {flight: true, min_apex: 0.922, final_position: [0.2, 0, 0.866], position_tolerance: 0.05}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-6}
  - {type: nominal_pose, weight: 0.1}                     # posture; the height follows the jump's waypoints
  - {type: upright, weight: 20}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: frame_target, weight: 1.0e5, frame: pelvis, waypoints: [   # apex, then the landing spot
      {time: 0.6, position: [0.1, 0, 0.946]},
      {time: 1.5, position: [0.2, 0, 0.866348]}]}
