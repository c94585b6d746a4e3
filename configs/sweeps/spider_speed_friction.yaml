# The spider walk (configs/spider_walk.yaml) over its target speed and the ground's friction:
# 4 speeds x 5 friction coefficients = 20 variants. Format: docs/sweeps.md.
#
#   scripts/sweep run configs/sweeps/spider_speed_friction.yaml          # on this machine
#   scripts/sweep submit configs/sweeps/spider_speed_friction.yaml --wait   # on a Slurm cluster
#   scripts/plot_sweep.py out/sweeps/spider_speed_friction/summary.csv torque_cost --x speed --y friction
schema_version: 1
name: spider_speed_friction
description: "Spider walk: target speed 0.25..1 m/s x Coulomb friction 0.2..1"
base: ../spider_walk.yaml            # relative to this file

parameters:
  speed:                             # [m/s] the root_velocity objective's target along +x
    key: objectives.1.velocity.0
    values: [0.25, 0.5, 0.75, 1.0]
  friction:                          # [-] Coulomb coefficient mu of the ground contact
    key: environment.contact.friction
    grid: {start: 0.2, stop: 1.0, num: 5}

metrics:
  distance: frames.-1.x.0            # [m] root x at the end (it starts at 0)
  speed_cost: solver.terms.root_velocity
  torque_cost: solver.terms.torque
  final_height: frames.-1.x.2        # [m] root z at the end

slurm:
  time: "00:30:00"                   # per array task
  mem: 1G
  cpus_per_task: 1
