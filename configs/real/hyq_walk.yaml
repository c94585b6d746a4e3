# Expected outcome: HyQ (IIT) (about 90 kg, 18 DOF, from ../shared/robots/example-robot-data,
# which must be beside the checkout) walks forward at 0.4 m/s for 4 s (at least 1.20 m) from
# its SRDF standing pose, trunk level; the optimizer picks the footfalls. 
# Needs ../shared: the robot is not part of this project (the suite skips it without).
schema_version: 1
name: hyq_walk
description: "HyQ (IIT) walks forward at 0.4 m/s for 4 s"
robot:
  urdf: ../../../shared/robots/example-robot-data/robots/hyq_description/robots/hyq_no_sensors.urdf
  package_paths: [../../../shared/robots]
  base: floating
  initial:                           # the SRDF's standing pose, the root raised by the foot sphere radius
    root_position: [0, 0, 0.597500]
    root_rpy: [0, 0, 0]
    joints: {
      lf_haa_joint: -0.2, lf_hfe_joint: 0.75, lf_kfe_joint: -1.5, lh_haa_joint: -0.2, lh_hfe_joint: -0.75, lh_kfe_joint: 1.5,
      rf_haa_joint: -0.2, rf_hfe_joint: 0.75, rf_kfe_joint: -1.5, rh_haa_joint: -0.2, rh_hfe_joint: -0.75, rh_kfe_joint: 1.5
    }
horizon: {duration: 4, dt: 0.01, frames_per_span: 2}
contacts:
  spheres:
    - {link: lf_foot, radius: 0.02}
    - {link: lh_foot, radius: 0.02}
    - {link: rf_foot, radius: 0.02}
    - {link: rh_foot, radius: 0.02}

expect: {min_distance: 1.20}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1e-06}
  - {type: root_velocity, weight: 10, velocity: [0.4, 0, 0]}
  - {type: root_height, weight: 100, height: 0.597500}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}
  - {type: torque_limit, weight: 10}
