# The quadruped bolted to the world (fixed base: no root coordinates, no constraints), with the
# terms a fixed base takes, for the device-evaluation tests (tests/gpu/test_device_evaluation.cpp).
# root_wrench is listed on purpose: a fixed base drops it.
schema_version: 1
name: fixed_base_terms
description: "Fixed-base quadruped with every term a fixed base takes"
robot:
  urdf: ../../robots/quadruped.urdf
  base: fixed
  initial:
    root_position: [0, 0, 0.5]
    root_rpy: [0, 0, 0.2]
    joints: {FL_hip_pitch: 0.8, FL_knee: -1.6, RR_hip_pitch: 0.8, RR_knee: -1.6}
horizon: {duration: 0.5, dt: 0.01, frames_per_span: 4}
environment:
  ground: {enabled: false}
objectives:
  - {type: frame_target, weight: 100, frame: FL_foot,
     waypoints: [{time: 0.1, position: [0.3, 0.2, 0.3]}, {time: 0.3, position: [0.35, 0.1, 0.25]}, {time: 0.5, position: [0.3, 0.2, 0.2]}]}
  - {type: com_velocity, weight: 5, velocity: [0.1, 0, 0]}
  - {type: torque, weight: 1.0e-3}
  - {type: torque_limit, weight: 1}
  - {type: nominal_pose, weight: 0.1}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 1.0e-3}
  - {type: speed_limit, weight: 2}
