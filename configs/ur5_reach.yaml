# Expected outcome: the ur5 (fixed base, from ../shared/robots/example-robot-data, which must
# be beside the checkout) moves its tool frame through three waypoints in 2 s and converges.
# Needs ../shared: the robot is not part of this project.
schema_version: 1
name: ur5_reach
description: "The ur5's tool passes through three waypoints"
robot:
  urdf: ../../shared/robots/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  package_paths: [../../shared/robots]
  base: fixed
  initial:
    joints: {shoulder_lift_joint: -1.2, elbow_joint: 1.5, wrist_1_joint: -1.8, wrist_2_joint: -1.57}
horizon: {duration: 2.0, dt: 0.01, frames_per_span: 4}
environment:
  ground: {enabled: false}
objectives:
  - {type: frame_target, weight: 1000, frame: tool0,
     waypoints: [{time: 0.7, position: [0.4, 0.2, 0.5]}, {time: 1.4, position: [0.3, -0.3, 0.6]}, {time: 2.0, position: [0.5, 0.0, 0.3]}]}
  - {type: torque, weight: 1.0e-4}
  - {type: smoothness, weight: 1.0e-5}
solver: {continuation_stages: 1}
