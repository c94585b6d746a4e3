#!/usr/bin/env python3
"""Convergence and physics plots of a trajopt result, as PNG files (matplotlib, no display).

usage: scripts/plot_result.py RESULT.json [--out DIR] [--dpi N]

Writes into DIR (default: plots/ beside RESULT.json):
  convergence.png     objective and constraint violation |C| (relative to the body weight)
                      against iteration (`run` results; `simulate` results plot the Newton
                      residual per frame instead)
  torques.png         every joint torque [N m or N] against time
  contact_forces.png  each contact sphere's normal-direction force (world z) [N] and their sum
                      against time, with the body weight for reference
  com_height.png      the centre of mass height [m] against time
The keys read are those of docs/output-format.md (schema version 1). matplotlib comes from
Debian's python3-matplotlib (scripts/setup.sh installs it); when the interpreter running this
script lacks it, the script re-runs itself with /usr/bin/python3.
"""
import argparse
import json
import os
import sys

try:
    import matplotlib
except ImportError:
    if os.path.exists("/usr/bin/python3") and os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    sys.exit("plot_result.py: matplotlib is not installed: apt-get install python3-matplotlib (or scripts/setup.sh)")
matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    sys.exit(f"plot_result.py: error: {message}")


def need(obj, key, where):
    if not isinstance(obj, dict) or key not in obj:
        fail(f"{where}: missing key '{key}': not a trajopt result.json (schema version 1)")
    return obj[key]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    print(f"wrote {path}")


def plot_convergence(result, path, dpi):
    solver = result.get("solver", {})
    history = solver.get("history")
    fig, ax = plt.subplots(figsize=(7, 4), dpi=dpi)
    if isinstance(history, list) and history:  # `run`: one record per SQP iteration
        # Each continuation stage counts its iterations from 1: number them on, and mark where
        # a stage begins.
        it = list(range(1, len(history) + 1))
        starts = [k + 1 for k in range(1, len(history)) if history[k]["iteration"] <= history[k - 1]["iteration"]]
        for s in starts:
            ax.axvline(s - 0.5, color="gray", ls=":", lw=1)
        weight = solver.get("constraint_inf", 0.0) / solver["constraint_inf_relative"] if solver.get("constraint_inf_relative") else None
        ax.semilogy(it, [max(h["objective"], 1e-300) for h in history], "-o", ms=3, label="objective")
        ax.set_xlabel("iteration (continuation stages one after another; dotted: a new stage)")
        ax.set_ylabel("objective", color="tab:blue")
        ax2 = ax.twinx()
        c = [h["constraint_inf"] / weight if weight else h["constraint_inf"] for h in history]
        ax2.semilogy(it, [max(v, 1e-300) for v in c], "-s", ms=3, color="tab:red", label="|C|")
        ax2.set_ylabel("constraint violation |C|" + (" / body weight" if weight else " [N]"), color="tab:red")
        ax.set_title(f"{result['task']['name']}: {solver.get('status', '?')} after {len(it)} iterations")
        ax.grid(True, which="both", alpha=0.3)
    elif isinstance(history, dict) and "residual" in history:  # `simulate`: Newton per frame
        res = history["residual"]
        ax.semilogy(range(len(res)), [max(r, 1e-300) for r in res], "-", lw=1)
        ax.set_xlabel("frame")
        ax.set_ylabel("final Newton residual / weight scale")
        ax.set_title(f"{result['task']['name']}: simulation residual per frame")
        ax.grid(True, which="both", alpha=0.3)
    else:
        ax.text(0.5, 0.5, "no convergence history in this result", ha="center", va="center")
        ax.set_axis_off()
    save(fig, path)


def plot_lines(times, series, labels, ylabel, title, path, dpi, extra=None):
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=dpi)
    for values, label in zip(series, labels):
        ax.plot(times, values, lw=1, label=label)
    if extra:
        extra(ax)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if 0 < len(labels) <= 24:
        ax.legend(fontsize=6, ncol=max(1, len(labels) // 8), loc="best")
    save(fig, path)


def main():
    parser = argparse.ArgumentParser(description="Plots of a trajopt result.json as PNG files.")
    parser.add_argument("result", help="result.json written by `trajopt run` or `trajopt simulate`")
    parser.add_argument("--out", help="output folder (default: plots/ beside the result)")
    parser.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    args = parser.parse_args()
    try:
        with open(args.result) as f:
            result = json.load(f)
    except OSError as e:
        fail(f"{args.result}: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(f"{args.result}:{e.lineno}:{e.colno}: invalid JSON: {e.msg}")
    if need(result, "schema_version", args.result) != 1:
        fail(f"{args.result}: schema_version {result['schema_version']} is not supported (expected 1)")
    robot = need(result, "robot", args.result)
    frames = need(result, "frames", args.result)
    need(result, "task", args.result)
    if not frames:
        fail(f"{args.result}: no frames")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.result)), "plots")
    os.makedirs(out, exist_ok=True)
    name = result["task"].get("name", "result")
    times = [need(f, "time", "frames") for f in frames]

    plot_convergence(result, os.path.join(out, "convergence.png"), args.dpi)

    joints = need(robot, "joint_names", "robot")
    torques = [[need(f, "torques", "frames")[j] for f in frames] for j in range(len(joints))]
    plot_lines(times, torques, joints, "joint torque [N m or N]", f"{name}: joint torques",
               os.path.join(out, "torques.png"), args.dpi)

    contacts = [c["name"] for c in need(robot, "contacts", "robot")]
    fz = [[need(f, "contact_forces", "frames")[c][2] for f in frames] for c in range(len(contacts))]
    weight = robot.get("total_mass", 0.0) * abs(need(robot, "gravity", "robot")[2])

    def total_and_weight(ax):
        if contacts:
            ax.plot(times, [sum(v) for v in zip(*fz)], "k-", lw=1.5, label="sum")
        if weight > 0:
            ax.axhline(weight, color="gray", ls="--", lw=1, label="body weight")

    plot_lines(times, fz, contacts, "contact force, world z [N]", f"{name}: contact forces",
               os.path.join(out, "contact_forces.png"), args.dpi, total_and_weight)

    com_z = [need(f, "com", "frames")[2] for f in frames]
    plot_lines(times, [com_z], ["centre of mass z"], "height [m]", f"{name}: centre of mass height",
               os.path.join(out, "com_height.png"), args.dpi)


if __name__ == "__main__":
    main()
