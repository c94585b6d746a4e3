# Every objective type at once on the quadruped (floating base), for the device-evaluation tests
# (tests/gpu/test_device_evaluation.cpp): root_velocity with a yaw rate and a start yaw, com_velocity,
# frame_target waypoints, nominal_pose with a named joint, root_wrench, torque_limit, joint_limit
# (FL_hip_roll starts 0.05 rad past its upper limit, RR_knee 0.02 rad past its lower one) and
# contact_slip and slip_limit (the feet touch the flat ground and the perturbed iterate slides them) besides the
# usual terms. Short horizon; not a motion anyone should solve for.
schema_version: 1
name: all_terms
description: "Every objective type on the quadruped"
robot:
  urdf: ../../robots/quadruped.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.326550952]
    root_rpy: [0, 0, 0.3]
    joints: {
      FL_hip_roll: 0.85, FL_hip_pitch: 0.8, FL_knee: -1.6,
      FR_hip_roll: 0.0, FR_hip_pitch: 0.8, FR_knee: -1.6,
      RL_hip_roll: 0.0, RL_hip_pitch: 0.8, RL_knee: -1.6,
      RR_hip_roll: 0.0, RR_hip_pitch: 0.8, RR_knee: -2.72
    }
horizon: {duration: 0.6, dt: 0.01, frames_per_span: 4}
environment:
  contact: {damping: 0.2}
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: torque_limit, weight: 1}
  - {type: root_wrench, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [0.4, 0.1, 0], yaw_rate: 0.3}
  - {type: com_velocity, weight: 2, velocity: [0.3, 0, 0]}
  - {type: root_height, weight: 100, height: 0.32}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0.3}
  - {type: frame_target, weight: 50, frame: FL_foot,
     waypoints: [{time: 0.2, position: [0.3, 0.15, 0.0]}, {time: 0.45, position: [0.4, 0.15, 0.05]}]}
  - {type: nominal_pose, weight: 0.5, joints: {FL_knee: -1.4}}
  - {type: smoothness, weight: 1.0e-5}
  - {type: joint_limit, weight: 100}
  - {type: contact_slip, weight: 1.0e3}
  - {type: speed_limit, weight: 2}
  - {type: slip_limit, weight: 1.0e3, speed: 0.05}
