#!/usr/bin/env python3
"""Headline figures of trajopt results, as a Markdown table (docs/results.md).

usage: scripts/summarize_results.py OUT_DIR...   (each holding result.json and trajectory.csv)

Per result: distance covered by the root along x and y, mean speed, the largest per-frame root
wrench residual relative to the body weight (what the Galerkin-projected constraint leaves),
the largest penetration of a contact sphere, the peak |torque| over its URDF effort limit,
iterations, wall time and the solver's status.
"""
import csv
import json
import math
import sys


def summarize(d):
    res = json.load(open(f"{d}/result.json"))
    rows = list(csv.DictReader(open(f"{d}/trajectory.csv")))
    robot, solver = res["robot"], res["solver"]
    mass = robot.get("total_mass_kg") or robot.get("total_mass")
    weight = mass * 9.81
    t0, t1 = rows[0], rows[-1]
    dx = float(t1["root_x"]) - float(t0["root_x"])
    dy = float(t1["root_y"]) - float(t0["root_y"])
    T = float(t1["time"]) - float(t0["time"])
    pen = max(float(v) for r in rows for k, v in r.items() if k.endswith("_pen"))
    # Per-frame root wrench residual (forces only, N) from result.json frames.
    worst_res = 0.0
    for f in res["frames"][2:]:
        rr = f.get("root_residual")
        if rr:
            worst_res = max(worst_res, math.sqrt(sum(v * v for v in rr[:3])))
    efforts = {}
    try:  # effort limits from the URDF the result names
        import xml.etree.ElementTree as ET
        for j in ET.parse(robot["source"]).getroot().iter("joint"):
            lim = j.find("limit")
            if lim is not None and float(lim.get("effort", "0")) > 0:
                efforts[j.get("name")] = float(lim.get("effort"))
    except (OSError, ET.ParseError):
        pass
    worst_ratio, worst_joint = 0.0, ""
    for k in rows[0]:
        if k.startswith("tau_"):
            j = k[4:]
            peak = max(abs(float(r[k])) for r in rows)
            if efforts.get(j):
                if peak / efforts[j] > worst_ratio:
                    worst_ratio, worst_joint = peak / efforts[j], j
    return {
        "task": res["task"]["name"],
        "distance_m": math.hypot(dx, dy),
        "speed_mps": math.hypot(dx, dy) / T if T > 0 else 0.0,
        "root_residual_rel": worst_res / weight,
        "constraint_rel": solver.get("constraint_inf_relative", float("nan")),
        "max_penetration_mm": 1000 * pen,
        "peak_torque_over_limit": worst_ratio,
        "worst_joint": worst_joint,
        "iterations": solver.get("iterations"),
        "seconds": solver.get("seconds"),
        "status": solver.get("status"),
    }


def main():
    print("| task | distance [m] | mean speed [m/s] | Galerkin |C| / mg | worst per-frame root force / mg | max penetration [mm] | peak torque / limit (joint) | iterations | wall [s] | status |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for d in sys.argv[1:]:
        s = summarize(d)
        print(f"| {s['task']} | {s['distance_m']:.2f} | {s['speed_mps']:.2f} | {s['constraint_rel']:.1e} | {s['root_residual_rel']:.2f} | "
              f"{s['max_penetration_mm']:.1f} | {s['peak_torque_over_limit']:.1f} ({s['worst_joint']}) | {s['iterations']} | {s['seconds']:.0f} | {s['status']} |")


if __name__ == "__main__":
    main()
