# Expected outcome: the spider walks at least 1.5 m forward (+x) in 4 s on flat ground, trunk
# level and pointing forward, with no gait or contact schedule given: the feet find their own.
#
# The default task: this is what the README's `scripts/setup.sh run` runs. Its content is that
# of configs/spider_walk.yaml (only these comments differ); keep the two identical.
# The spider (robots/spider.urdf, 18 DOF) walks forward at 0.5 m/s from its standing pose.
# Schema: docs/task-format.md.
schema_version: 1
name: spider_walk
description: "The spider walks forward at 0.5 m/s for 4 s (at least 1.5 m)"

robot:
  urdf: ../robots/spider.urdf        # relative to this file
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
  # The limits as constraints (docs/optimizer.md, "Weight schedules", "Augmented objectives"):
  # weights raised over six solves, then multiplier rounds until the torque and joint-limit excess
  # is gone; slip alone by its schedule (ending at 2e7: 1e7 left 5.1 cm/s, 3e7 8.5 cm/s).
  - {type: torque_limit, schedule: [10, 30, 100, 1.0e3, 3.0e3, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 30, 100, 1.0e3, 3.0e3, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e3, 1.0e4, 3.0e4, 1.0e5, 1.0e6, 2.0e7]}

solver: {initial_guess: stepping}   # start with planted, stepping feet: lower torques than the pose guess (docs/results.md)
