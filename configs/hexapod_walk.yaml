# Expected outcome: the hexapod (robots/hexapod.urdf, 24 DOF, 3.8 kg) walks forward at about
# 0.3 m/s for 4 s (at least 1 m) from standing, body level, with a gait of its own choosing.
schema_version: 1
name: hexapod_walk
description: "The hexapod walks forward at 0.3 m/s for 4 s"
robot:
  urdf: ../robots/hexapod.urdf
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
horizon: {duration: 4.0, dt: 0.01, frames_per_span: 2}   # 2 frames per knot span: the per-frame dynamics need the resolution (docs/results.md)
contacts:
  links: [FL_foot, ML_foot, RL_foot, FR_foot, MR_foot, RR_foot]
expect: {min_distance: 1.0}   # checked by trajopt report and the suite (scripts/run_suite.py)

objectives:
  - {type: torque, weight: 3.0e-4}
  - {type: root_velocity, weight: 10, velocity: [0.3, 0, 0]}
  - {type: root_height, weight: 100, height: 0.095809306}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  # The limits as constraints (docs/optimizer.md, "Weight schedules", "Augmented objectives"):
  # weights raised over four solves, then multiplier rounds until the torque and joint-limit
  # excess is gone; slip alone by its schedule, ending at 1e8 (1e7 left 0.10 m/s once warm starts
  # were no longer lifted twice, 2026-12-18; 3e7 left 0.036 m/s then and 0.06 after the CPU BCR's
  # LDL^T, 2026-12-21; 1e8: 0.03 m/s, docs/results.md).
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [3.0e4, 3.0e5, 3.0e6, 1.0e8]}
