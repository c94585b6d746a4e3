# Expected outcome: the hexapod ends on the top tread (root at least 0.07 m higher than at the start). The steps are lower than the issue's 10 cm: the robot stands 9.6 cm tall.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: hexapod_stairs
description: "The hexapod climbs three 3 cm steps"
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
horizon: {duration: 5.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, ML_foot, RL_foot, FR_foot, MR_foot, RR_foot]

environment:
  stairs:
    - {start: [0.3, 0], step_height: 0.03, step_depth: 0.2, num_steps: 3}

expect: {min_height_gain: 0.072, min_distance: 0.84}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 3.0e-4}
  - {type: root_velocity, weight: 10, velocity: [0.21, 0, 0]}
  - {type: nominal_pose, weight: 0.1}                     # posture instead of a height (the ground rises)
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: torque_limit, weight: 10}                      # stay within the URDF effort limits
  - {type: frame_target, weight: 100, frame: body, waypoints: [{time: 5.0, position: [1.050, 0, 0.185809]}]}   # on the top tread
