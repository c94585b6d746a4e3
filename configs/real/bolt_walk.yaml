# Expected outcome: Bolt (ODRI biped with point feet) (1.25 kg, 12 DOF, from ../shared/robots/example-robot-data,
# which must be beside the checkout) walks forward at 0.2 m/s for 3 s (at least 0.45 m) from
# its SRDF standing pose, trunk level; the optimizer picks the footfalls. Point feet: it cannot stand still, so it must keep stepping.
# Needs ../shared: the robot is not part of this project (the suite skips it without).
schema_version: 1
name: bolt_walk
description: "Bolt (ODRI biped with point feet) walks forward at 0.2 m/s for 3 s"
robot:
  urdf: ../../../shared/robots/example-robot-data/robots/bolt_description/robots/bolt.urdf
  package_paths: [../../../shared/robots]
  base: floating
  initial:                           # the SRDF's standing pose, the root raised by the foot sphere radius
    root_position: [0, 0, 0.364874]
    root_rpy: [0, 0, 0]
    joints: {
      FL_HAA: -0.3, FL_HFE: 0.78539816, FL_KFE: -1.57079633, FR_HAA: 0.3, FR_HFE: 0.78539816, FR_KFE: -1.57079633
    }
horizon: {duration: 3, dt: 0.01, frames_per_span: 2}
contacts:
  spheres:
    - {link: FL_FOOT, radius: 0.01}
    - {link: FR_FOOT, radius: 0.01}

expect: {min_distance: 0.45}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1e-03}
  - {type: root_velocity, weight: 10, velocity: [0.2, 0, 0]}
  - {type: root_height, weight: 100, height: 0.364874}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}
  - {type: torque_limit, weight: 10}
