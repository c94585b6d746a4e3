# Expected outcome: the spider ends on the top tread (root x beyond 0.75 m, root z at least 0.09 m above its start) without its body touching a riser. The steps are 3 cm, not the 10 cm of the issue: the spider stands 7.8 cm tall (docs/results.md).
# Part of the locomotion suite (docs/results.md, scripts/run_suite.sh). Schema: docs/task-format.md.
schema_version: 1
name: spider_stairs
description: "The spider climbs three 3 cm steps"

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

horizon: {duration: 5.0, dt: 0.01, frames_per_span: 2}

contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]   # spheres from the feet's collision geometry

environment:
  stairs:
    - {start: [0.3, 0], step_height: 0.03, step_depth: 0.2, num_steps: 3}

expect: {min_height_gain: 0.08, min_distance: 0.75}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 10, velocity: [0.2, 0, 0]}
  - {type: upright, weight: 10}
  - {type: heading, weight: 10, yaw: 0}
  - {type: nominal_pose, weight: 0.1}                     # keep the standing posture (root height follows the treads)
  - {type: frame_target, weight: 100, frame: body, waypoints: [{time: 5.0, position: [0.9, 0, 0.167658358]}]}   # on the top tread
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance (docs/results.md)
  - {type: torque_limit, weight: 10}                      # within the URDF effort limits
