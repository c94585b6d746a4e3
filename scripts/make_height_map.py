#!/usr/bin/env python3
"""Writes the suite's rough-ground height map (configs/terrain/rough_2cm.csv), reproducibly.

    scripts/make_height_map.py [OUT.csv] [--amplitude 0.02] [--seed 7]

A CSV grid of heights [m] (row = y, column = x; docs/task-format.md, environment.height_map)
from x = -0.5 to 3.0 m and y = -0.5 to 0.5 m every 0.05 m: a sum of a few smooth random bumps
(sines of random direction, wavelength 0.2-0.6 m), scaled so the highest point is `amplitude`
above the lowest, and faded to flat ground within 0.3 m of the origin so that the robot starts
standing on a level patch.
"""
import argparse
import math
import random

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("out", nargs="?", default="configs/terrain/rough_2cm.csv")
ap.add_argument("--amplitude", type=float, default=0.02, help="peak-to-trough height [m]")
ap.add_argument("--seed", type=int, default=7)
a = ap.parse_args()

rng = random.Random(a.seed)
waves = []
for _ in range(6):
    angle = rng.uniform(0, math.pi)
    k = 2 * math.pi / rng.uniform(0.2, 0.6)
    waves.append((k * math.cos(angle), k * math.sin(angle), rng.uniform(0, 2 * math.pi)))
cell, x0, y0, nx, ny = 0.05, -0.5, -0.5, 71, 21
raw = [[sum(math.sin(kx * (x0 + i * cell) + ky * (y0 + j * cell) + p) for kx, ky, p in waves) for i in range(nx)]
       for j in range(ny)]
lo = min(min(r) for r in raw)
hi = max(max(r) for r in raw)
with open(a.out, "w") as f:
    for j in range(ny):
        row = []
        for i in range(nx):
            x, y = x0 + i * cell, y0 + j * cell
            fade = min(1.0, max(0.0, (math.hypot(x, y) - 0.3) / 0.3))  # flat within 0.3 m, full from 0.6 m
            row.append(f"{fade * a.amplitude * (raw[j][i] - lo) / (hi - lo):.5f}")
        f.write(",".join(row) + "\n")
