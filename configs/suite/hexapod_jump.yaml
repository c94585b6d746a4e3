# Expected outcome: the hexapod leaves the ground with every foot, its root passes above 0.131 m, and it lands standing about 15 cm ahead.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: hexapod_jump
description: "The hexapod jumps 15 cm forward"
robot:
  urdf: ../../robots/hexapod.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.095809306]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_yaw: 0.0, FL_hip_pitch: -0.4, FL_knee: 1.5,
      ML_hip_yaw: 0.0, ML_hip_pitch: -0.4, ML_knee: 1.5,
      RL_hip_yaw: 0.0, RL_hip_pitch: -0.4, RL_knee: 1.5,
      FR_hip_yaw: 0.0, FR_hip_pitch: -0.4, FR_knee: 1.5,
      MR_hip_yaw: 0.0, MR_hip_pitch: -0.4, MR_knee: 1.5,
      RR_hip_yaw: 0.0, RR_hip_pitch: -0.4, RR_knee: 1.5
    }
horizon: {duration: 1.5, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, ML_foot, RL_foot, FR_foot, MR_foot, RR_foot]

expect: {flight: true, min_apex: 0.131, final_position: [0.15, 0, 0.096], position_tolerance: 0.04}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 3.0e-4}
  - {type: nominal_pose, weight: 0.1}                     # posture; the height follows the jump's waypoints
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: torque_limit, weight: 10}                      # stay within the URDF effort limits
  - {type: frame_target, weight: 1.0e5, frame: body, waypoints: [   # apex, then the landing spot
      {time: 0.6, position: [0.075, 0, 0.146]},
      {time: 1.5, position: [0.15, 0, 0.095809]}]}
