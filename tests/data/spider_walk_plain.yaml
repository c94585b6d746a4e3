# The spider's walk as configs/spider_walk.yaml was before it took weight schedules and multiplier
# rounds (session 10): one solve, the objectives in a fixed order. The CLI, render and sweep tests
# run this copy and override its objectives by index (objectives.7 is torque_limit), so tuning the
# shipped task does not change what they test.
schema_version: 1
name: spider_walk_plain
description: "The spider walks forward at 0.5 m/s for 4 s (at least 1.5 m)"

robot:
  urdf: ../../robots/spider.urdf     # relative to this file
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

horizon: {duration: 4.0, dt: 0.01, frames_per_span: 2}   # 2 frames per knot span: the per-frame dynamics need the resolution (docs/results.md)

contacts:
  links: [FL_foot, FR_foot, RL_foot, RR_foot]   # spheres from the feet's collision geometry

expect: {min_distance: 1.5}   # checked by trajopt report and the suite (scripts/run_suite.py)

objectives:
  - {type: torque, weight: 1.0e-3}                        # effort, small: shapes, does not dominate
  - {type: root_velocity, weight: 10, velocity: [0.5, 0, 0]}   # walk forward at 0.5 m/s
  - {type: root_height, weight: 100, height: 0.077658358}      # keep the standing height
  - {type: upright, weight: 10}                           # trunk level
  - {type: heading, weight: 10, yaw: 0}                   # keep pointing along +x
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance, not only on average (docs/results.md)
  - {type: torque_limit, weight: 10}                      # stay within the URDF effort limits

solver: {initial_guess: stepping}   # start with planted, stepping feet: lower torques than the pose guess (docs/results.md)
