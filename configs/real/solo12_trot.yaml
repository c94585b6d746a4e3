# Expected outcome: Solo-12 (open-dynamic-robot-initiative, from ../shared/robots/example-robot-data,
# which must be beside the checkout; 2.5 kg, 18 DOF) trots forward at 0.5 m/s for 3 s (at least
# 1.1 m) from its SRDF standing pose, trunk level; the optimizer picks the footfalls.
# Needs ../shared: the robot is not part of this project (the suite skips it without).
schema_version: 1
name: solo12_trot
description: "Solo-12 trots forward at 0.5 m/s for 3 s"
robot:
  urdf: ../../../shared/robots/example-robot-data/robots/solo_description/robots/solo12.urdf
  package_paths: [../../../shared/robots]
  base: floating
  initial:                           # the SRDF's "standing" pose, root lowered onto the feet
    root_position: [0, 0, 0.232]
    root_rpy: [0, 0, 0]
    joints: {
      FL_HAA: 0.1, FL_HFE: 0.8, FL_KFE: -1.6, FR_HAA: -0.1, FR_HFE: 0.8, FR_KFE: -1.6,
      HL_HAA: 0.1, HL_HFE: -0.8, HL_KFE: 1.6, HR_HAA: -0.1, HR_HFE: -0.8, HR_KFE: 1.6
    }
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}
contacts:                            # one sphere per foot (its collision mesh is a ball of about 1.6 cm)
  spheres:
    - {link: FL_FOOT, radius: 0.016}
    - {link: FR_FOOT, radius: 0.016}
    - {link: HL_FOOT, radius: 0.016}
    - {link: HR_FOOT, radius: 0.016}

expect: {min_distance: 1.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [0.5, 0, 0]}
  - {type: root_height, weight: 100, height: 0.232}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 10}
  # The limits and the slip as constraints (docs/optimizer.md, "Augmented objectives"): weights
  # raised over four solves, then up to 14 multiplier rounds on the torque, joint-limit and slip
  # excess (slip_limit: tangential speed of a loaded foot beyond 2.5 cm/s); contact_slip shapes
  # the stance early on. contact_slip scheduled alone to 1e7 left 0.60 m/s of slip and 12 mm of
  # penetration once warm starts were lifted once (docs/results.md). contact_slip ends at 3e6
  # since the SQP's second-order correction (2026-12-22): ending at 1e5 it left 0.09 m/s.
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e3, 1.0e4, 1.0e5, 3.0e6]}
  - {type: slip_limit, schedule: [1.0e3, 1.0e4, 1.0e5, 1.0e6], augmented: true}
solver: {augmented_rounds: 14}
