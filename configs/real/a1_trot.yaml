# Expected outcome: Unitree A1 (13.7 kg, 18 DOF, from ../shared/robots/example-robot-data,
# which must be beside the checkout) trots forward at 0.5 m/s for 3 s (at least 1.12 m) from
# its SRDF standing pose, trunk level; the optimizer picks the footfalls. Its trunk mesh (trunk.dae) is missing from example-robot-data: the run must still work, and renders draw a placeholder box.
# Needs ../shared: the robot is not part of this project (the suite skips it without).
schema_version: 1
name: a1_trot
description: "Unitree A1 trots forward at 0.5 m/s for 3 s"
robot:
  urdf: ../../../shared/robots/example-robot-data/robots/a1_description/urdf/a1.urdf
  package_paths: [../../../shared/robots]
  base: floating
  initial:                           # the SRDF's standing pose, the root raised by the foot sphere radius
    root_position: [0, 0, 0.280000]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_joint: 0.0, FL_thigh_joint: 0.8, FL_calf_joint: -1.81, FR_hip_joint: 0.0, FR_thigh_joint: 0.8, FR_calf_joint: -1.81,
      RL_hip_joint: 0.0, RL_thigh_joint: 0.8, RL_calf_joint: -1.81, RR_hip_joint: 0.0, RR_thigh_joint: 0.8, RR_calf_joint: -1.81
    }
horizon: {duration: 3, dt: 0.01, frames_per_span: 2}
contacts:
  spheres:
    - {link: FL_foot, radius: 0.02}
    - {link: FR_foot, radius: 0.02}
    - {link: RL_foot, radius: 0.02}
    - {link: RR_foot, radius: 0.02}

expect: {min_distance: 1.12}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1e-05}
  - {type: root_velocity, weight: 10, velocity: [0.5, 0, 0]}
  - {type: root_height, weight: 100, height: 0.280000}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}
  - {type: torque_limit, weight: 10}
