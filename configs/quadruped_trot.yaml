# Expected outcome: the quadruped (robots/quadruped.urdf, 18 DOF, 13.7 kg) moves forward at
# about 0.8 m/s for 3 s (at least 1.8 m) from its standing pose, trunk level; the optimizer
# picks the footfalls (a trot-like diagonal gait is the expected pattern, not imposed).
schema_version: 1
name: quadruped_trot
description: "The quadruped moves forward at 0.8 m/s for 3 s"
robot:
  urdf: ../robots/quadruped.urdf
  base: floating
  initial:
    root_position: [0, 0, 0.326550952]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_roll: 0.0, FL_hip_pitch: 0.8, FL_knee: -1.6,
      FR_hip_roll: 0.0, FR_hip_pitch: 0.8, FR_knee: -1.6,
      RL_hip_roll: 0.0, RL_hip_pitch: 0.8, RL_knee: -1.6,
      RR_hip_roll: 0.0, RR_hip_pitch: 0.8, RR_knee: -1.6
    }
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}   # 2 frames per knot span: the per-frame dynamics need the resolution (docs/results.md)
contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]
expect: {min_distance: 1.8}   # checked by trajopt report and the suite (scripts/run_suite.py)

objectives:
  - {type: torque, weight: 1.0e-5}
  - {type: root_velocity, weight: 10, velocity: [0.8, 0, 0]}
  - {type: root_height, weight: 100, height: 0.326550952}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: torque_limit, weight: 10}
  - {type: smoothness, weight: 1.0e-6}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
