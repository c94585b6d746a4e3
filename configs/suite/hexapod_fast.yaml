# Expected outcome: the hexapod covers at least 1.44 m in 3 s with a faster gait than its walk.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.py). Schema: docs/task-format.md.
schema_version: 1
name: hexapod_fast
description: "The hexapod moves forward at 0.6 m/s for 3 s"
robot:
  urdf: ../../robots/hexapod.urdf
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
horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}
contacts:
  links: [FL_foot, ML_foot, RL_foot, FR_foot, MR_foot, RR_foot]

expect: {min_distance: 1.44}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 3.0e-4}
  - {type: root_velocity, weight: 10, velocity: [0.6, 0, 0]}
  - {type: root_height, weight: 100, height: 0.095809306}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  # The limits as constraints (docs/optimizer.md, "Weight schedules", "Augmented objectives"):
  # weights raised over four solves, then multiplier rounds until the torque and joint-limit
  # excess is gone; slip alone by its schedule.
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e4, 1.0e5, 1.0e6, 1.0e7]}
  # The slip threshold as a constraint too, lightly weighted so that the limits keep their say
  # (slip_limit: a loaded foot's tangential speed beyond 2.5 cm/s; docs/results.md, "Limits and
  # slip as constraints on more tasks": 1e3 -> 1e6 with contact_slip held at 1e5 left the torque
  # at 1.05 of the limit; contact_slip alone, one touchdown at 2.6 m/s).
  - {type: slip_limit, schedule: [100, 1.0e3, 1.0e4, 1.0e5], augmented: true}
solver: {augmented_rounds: 14}
