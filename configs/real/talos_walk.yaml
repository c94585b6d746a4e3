# Expected outcome: TALOS (PAL Robotics, talos_reduced) (90 kg, 38 DOF, from ../shared/robots/example-robot-data,
# which must be beside the checkout) walks forward at 0.2 m/s for 3 s (at least 0.45 m) from
# its SRDF standing pose, trunk level; the optimizer picks the footfalls. Flat feet: four spheres at the corners of each sole (about 0.2 x 0.1 m).
# Needs ../shared: the robot is not part of this project (the suite skips it without).
schema_version: 1
name: talos_walk
description: "TALOS (PAL Robotics, talos_reduced) walks forward at 0.2 m/s for 3 s"
robot:
  urdf: ../../../shared/robots/example-robot-data/robots/talos_data/robots/talos_reduced.urdf
  package_paths: [../../../shared/robots]
  base: floating
  initial:                           # the SRDF's standing pose, the root raised by the foot sphere radius
    root_position: [0, 0, 1.029270]
    root_rpy: [0, 0, 0]
    joints: {
      leg_left_3_joint: -0.411354, leg_left_4_joint: 0.859395, leg_left_5_joint: -0.448041, leg_left_6_joint: -0.001708,
      leg_right_3_joint: -0.411354, leg_right_4_joint: 0.859395, leg_right_5_joint: -0.448041, leg_right_6_joint: -0.001708,
      arm_left_1_joint: 0.25847, arm_left_2_joint: 0.173046, arm_left_4_joint: -0.525366, arm_left_7_joint: 0.1,
      arm_right_1_joint: -0.25847, arm_right_2_joint: -0.173046, arm_right_4_joint: -0.525366, arm_right_7_joint: 0.1, torso_2_joint: 0.006761
    }
horizon: {duration: 3, dt: 0.01, frames_per_span: 2}
contacts:
  spheres:
    - {link: left_sole_link, position: [0.1, 0.05, 0.01], radius: 0.01}
    - {link: left_sole_link, position: [0.1, -0.05, 0.01], radius: 0.01}
    - {link: left_sole_link, position: [-0.1, 0.05, 0.01], radius: 0.01}
    - {link: left_sole_link, position: [-0.1, -0.05, 0.01], radius: 0.01}
    - {link: right_sole_link, position: [0.1, 0.05, 0.01], radius: 0.01}
    - {link: right_sole_link, position: [0.1, -0.05, 0.01], radius: 0.01}
    - {link: right_sole_link, position: [-0.1, 0.05, 0.01], radius: 0.01}
    - {link: right_sole_link, position: [-0.1, -0.05, 0.01], radius: 0.01}

expect: {min_distance: 0.45}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1e-06}
  - {type: root_velocity, weight: 10, velocity: [0.2, 0, 0]}
  - {type: root_height, weight: 100, height: 1.029270}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}
  - {type: torque_limit, weight: 10}
