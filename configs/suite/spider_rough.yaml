# Expected outcome: the spider covers at least 1.2 m over a height map with bumps of up to 2 cm, trunk level, without its body touching the ground.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.sh). Schema: docs/task-format.md.
schema_version: 1
name: spider_rough
description: "The spider walks across rough ground at 0.4 m/s for 4 s"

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

horizon: {duration: 4.0, dt: 0.01, frames_per_span: 2}

contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]   # spheres from the feet's collision geometry

environment:
  ground: {enabled: false}
  height_map: {file: ../terrain/rough_2cm.csv, origin: [-0.5, -0.5], cell: 0.05}

expect: {min_distance: 1.2}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [0.4, 0, 0]}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: nominal_pose, weight: 0.1}
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance (docs/results.md)
  - {type: torque_limit, weight: 10}                      # within the URDF effort limits
