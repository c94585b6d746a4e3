# Expected outcome: the biped (robots/biped.urdf, 18 DOF, 29 kg) walks forward at about
# 0.4 m/s for 3 s (at least 1 m) from standing, pelvis level, alternating its feet by itself.
schema_version: 1
name: biped_walk
description: "The biped walks forward at 0.4 m/s for 3 s"
robot:
  urdf: ../robots/biped.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.866348353]
    root_rpy: [0, 0, 0]
    joints: {
      L_hip_yaw: 0.0, L_hip_roll: 0.0, L_hip_pitch: -0.35, L_knee: 0.7, L_ankle_pitch: -0.35, L_ankle_roll: 0.0,
      R_hip_yaw: 0.0, R_hip_roll: 0.0, R_hip_pitch: -0.35, R_knee: 0.7, R_ankle_pitch: -0.35, R_ankle_roll: 0.0
    }
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}   # 2 frames per knot span: the per-frame dynamics need the resolution (docs/results.md)
contacts:
  links: [L_foot, R_foot]
expect: {min_distance: 1.0}   # checked by trajopt report and the suite (scripts/run_suite.py)

objectives:
  - {type: torque, weight: 1.0e-6}
  - {type: root_velocity, weight: 10, velocity: [0.4, 0, 0]}
  - {type: root_height, weight: 100, height: 0.85}
  - {type: upright, weight: 20}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)

solver: {initial_guess: stepping}   # start with planted, stepping feet: lower torques than the pose guess (docs/results.md)
