#!/usr/bin/env python3
"""Open-loop replay of an optimized motion: how far does the simulated root leave the optimized one?

    scripts/replay_drift.py TASK.yaml RESULT_DIR [--duration 1.0] [--trajopt build/apps/trajopt] [--set K=V]...

Runs `trajopt simulate TASK --torques RESULT_DIR/trajectory.csv --start RESULT_DIR/result.json`
(the optimized joint torques, applied open loop from the optimized motion's own first two frames:
its start pose, lifted to contact equilibrium by the solver, and its start velocity) and prints the largest distance between the simulated and
the optimized root position [m] up to a few times, and overall. Then two figures that say why a
replay leaves: the growth rate of the deviation (a least-squares line through log distance
against time where the distance is between 1e-10 and 1e-3 m: an open-loop unstable motion
amplifies any rounding by e^(rate t)), and `trajopt simulate --one-step` (how many frames one
step from the result's own history reproduces: a frame it does not is one where the step
equations have another solution). Last, the same torques with PD feedback towards the optimized
joint motion (`trajopt simulate --track`, gains --kp / --kd, default 10 and 0.5 x the total
mass): how close the root stays and how much feedback that takes against the feed-forward. A
motion that tracks with next to no feedback is a solution of the dynamics with its own torques
that open-loop rounding alone would leave. Exit code 0; the numbers are the result (a
measurement, not a test).
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile


def read_root(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [(float(r["time"]), float(r["root_x"]), float(r["root_y"]), float(r["root_z"])) for r in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("task")
    ap.add_argument("result_dir")
    ap.add_argument("--duration", type=float, default=1.0, help="replayed time [s] (default 1)")
    ap.add_argument("--trajopt", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "trajopt"))
    ap.add_argument("--set", action="append", default=[], help="task overrides the optimization used")
    ap.add_argument("--kp", type=float, help="tracking stiffness [N m/rad] (default 10 x total mass)")
    ap.add_argument("--kd", type=float, help="tracking damping [N m s/rad] (default 0.5 x total mass)")
    a = ap.parse_args()
    optimized = read_root(os.path.join(a.result_dir, "trajectory.csv"))
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [a.trajopt, "-q", "simulate", a.task, "--torques", os.path.join(a.result_dir, "trajectory.csv"),
               "--start", os.path.join(a.result_dir, "result.json"), "--duration", str(a.duration), "--out", tmp]
        for s in a.set:
            cmd += ["--set", s]
        open_loop = subprocess.run(cmd, capture_output=True, text=True)
        stopped = None
        if open_loop.returncode != 0:  # a step without a solution: say where, and go on with the rest
            stopped = next((l.split("] ", 2)[-1] for l in open_loop.stderr.splitlines() + open_loop.stdout.splitlines()
                            if "error" in l), "trajopt simulate failed with exit code %d" % open_loop.returncode)
            simulated = []
        else:
            simulated = read_root(os.path.join(tmp, "trajectory.csv"))
        one_step = subprocess.run(cmd[:1] + ["simulate"] + cmd[3:] + ["--one-step"], capture_output=True, text=True,
                                  check=True)
        summary = [l.split("] ", 2)[-1].split("; wrote")[0] for l in one_step.stdout.splitlines() + one_step.stderr.splitlines()
                   if "reproduces" in l]
        track_cmd = cmd[:1] + ["simulate"] + cmd[3:] + ["--track"]
        if a.kp is not None:
            track_cmd += ["--kp", str(a.kp)]
        if a.kd is not None:
            track_cmd += ["--kd", str(a.kd)]
        tracked = subprocess.run(track_cmd, capture_output=True, text=True)
        for l in tracked.stdout.splitlines() + tracked.stderr.splitlines():
            if "tracking:" in l:
                summary.append("tracked (" + ("kp %g" % a.kp if a.kp is not None else "default gains") + "): " +
                               l.split("tracking: ", 1)[1].split("; wrote")[0])
            elif "error" in l:
                summary.append("tracked: " + l.split("] ", 2)[-1])
    worst, marks, growth = 0.0, {}, []
    checkpoints = [t for t in (0.1, 0.25, 0.5, 1.0, 2.0, 4.0) if t <= a.duration + 1e-9]
    for (t, x, y, z), (_, xo, yo, zo) in zip(simulated, optimized):
        dist = math.dist((x, y, z), (xo, yo, zo))
        worst = max(worst, dist)
        if 1e-10 < dist < 1e-3:
            growth.append((t, math.log(dist)))
        for c in checkpoints:
            if c not in marks and t >= c - 1e-9:
                marks[c] = worst
    if stopped:
        print("open loop: " + stopped[:240])
    else:
        print(" ".join(f"{c:g}s: {1e3 * marks.get(c, worst):.1f} mm" for c in checkpoints) + f" | max {1e3 * worst:.1f} mm")
    if len(growth) >= 3:
        mt = sum(t for t, _ in growth) / len(growth)
        ml = sum(l for _, l in growth) / len(growth)
        rate = sum((t - mt) * (l - ml) for t, l in growth) / max(1e-30, sum((t - mt) ** 2 for t, _ in growth))
        print(f"deviation growth: {rate:.1f} /s (e-folding {1e3 / rate:.1f} ms) over {growth[0][0]:.2f}-{growth[-1][0]:.2f} s"
              if rate > 0 else f"deviation growth: none ({rate:.1f} /s)")
    for line in summary:
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
