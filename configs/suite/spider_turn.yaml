# Expected outcome: the spider's heading ends within 10 degrees of +90 degrees with its root within 10 cm of where it started.
# Part of the locomotion suite (docs/results.md, scripts/run_suite.sh). Schema: docs/task-format.md.
schema_version: 1
name: spider_turn
description: "The spider turns in place by 90 degrees (counter-clockwise) in 3 s"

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

expect: {final_yaw_deg: 90, yaw_tolerance_deg: 10, max_distance: 0.1}   # checked by trajopt report and the suite

objectives:
  - {type: torque, weight: 1.0e-3}
  - {type: root_velocity, weight: 50, velocity: [0, 0, 0], yaw_rate_deg: 32.73}   # stay put and turn 90 deg in 3 s: 90 / (3 - 0.25) deg/s after the 0.5 s start-up ramp (docs/task-format.md)
  - {type: root_height, weight: 100, height: 0.077658358}
  - {type: upright, weight: 10}
  - {type: smoothness, weight: 1.0e-5}                    # damp jitter
  - {type: root_wrench, weight: 10}                       # every frame in balance (docs/results.md)
  # The limits as constraints (docs/optimizer.md, "Weight schedules", "Augmented objectives"):
  # weights raised over four solves, then multiplier rounds until the torque and joint-limit
  # excess is gone; slip alone by its schedule, whose fifth solve at 3e7 takes the slip from
  # 0.14 to 0.04 m/s (measured 2026-12-22; ending at 1e8 instead left 0.16 to 0.18 m/s).
  - {type: torque_limit, schedule: [10, 100, 1.0e3, 1.0e4, 1.0e4], augmented: true}
  - {type: joint_limit, schedule: [10, 100, 1.0e3, 1.0e4, 1.0e4], augmented: true}
  - {type: contact_slip, schedule: [1.0e4, 1.0e5, 1.0e6, 1.0e7, 3.0e7]}
