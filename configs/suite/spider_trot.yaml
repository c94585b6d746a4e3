# Expected outcome: the spider covers at least 2.5 m forward in 3 s with a faster gait than its walk (shorter stance, diagonal pairs).
# Part of the locomotion suite (docs/results.md, scripts/run_suite.sh). Schema: docs/task-format.md.
schema_version: 1
name: spider_trot
description: "The spider runs forward at 1.0 m/s for 3 s (at least 2.5 m)"

robot:
  urdf: ../../robots/spider.urdf        # relative to this file
  base: floating
  initial:                           # the standing pose of robots/README.md
    root_position: [0, 0, 0.077658358]
    root_rpy: [0, 0, 0]
    joints: {
      FL_hip_yaw: 0.0, FL_hip_pitch: -0.6, FL_knee: 1.7,
      FR_hip_yaw: 0.0, FR_hip_pitch: -0.6, FR_knee: 1.7,
      RL_hip_yaw: 0.0, RL_hip_pitch: -0.6, RL_knee: 1.7,
      RR_hip_yaw: 0.0, RR_hip_pitch: -0.6, RR_knee: 1.7
    }
  # no final pose: where the spider ends up is the optimizer's choice

horizon: {duration: 3.0, dt: 0.01, frames_per_span: 2}

contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]   # spheres from the feet's collision geometry

expect: {min_distance: 2.5}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [1.0, 0, 0]}   # twice the walking speed
  - {type: root_height, weight: 100, height: 0.077658358}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance (docs/results.md)
  - {type: torque_limit, weight: 10}                      # within the URDF effort limits
