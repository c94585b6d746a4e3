# 64 short variants of the spider walk (1 s horizon, at most 20 SQP iterations per continuation
# stage): 8 target speeds x 8 friction coefficients. The throughput benchmark of
# docs/performance.md (`scripts/sweep bench`); also a quick smoke test of a cluster setup.
schema_version: 1
name: spider_short_64
description: "Spider walk, 1 s: target speed 0.2..0.9 m/s x friction 0.3..1.0"
base: ../spider_walk.yaml

set:
  horizon.duration: 1.0
  solver.max_iterations: 20

parameters:
  speed:
    key: objectives.1.velocity.0
    grid: {start: 0.2, stop: 0.9, num: 8}
  friction:
    key: environment.contact.friction
    grid: {start: 0.3, stop: 1.0, num: 8}

metrics:
  distance: frames.-1.x.0
  torque_cost: solver.terms.torque

slurm: {time: 10, mem: 500M, cpus_per_task: 1, chunk: 8}
