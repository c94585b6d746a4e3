# Expected outcome: the quadruped leaves the ground with every foot, its root passes above 0.397 m, and it lands standing about 30 cm ahead.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: quadruped_jump
description: "The quadruped jumps 30 cm forward"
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
horizon: {duration: 1.5, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]

expect: {flight: true, min_apex: 0.397, final_position: [0.3, 0, 0.327], position_tolerance: 0.07}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-5}
  - {type: nominal_pose, weight: 0.1}                     # posture; the height follows the jump's waypoints
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: frame_target, weight: 1.0e5, frame: trunk, waypoints: [   # apex, then the landing spot
      {time: 0.6, position: [0.15, 0, 0.427]},
      {time: 1.5, position: [0.3, 0, 0.326551]}]}
