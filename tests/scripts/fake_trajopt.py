"""A stand-in for `trajopt` in the tests of scripts/run_suite.py's and scripts/update_results.py's
tables: `run TASK --out DIR [--device cpu|cuda]` writes a result.json with what run_suite.py reads
(solver section with backend and device, two frames), its iterations and seconds derived from
the task's name and the device; a task named broken* fails (exit 1). `report RESULT --json`
prints a report with every check passing but the slip."""
import json
import os
import sys

CARD = "NVIDIA Fake Card 80GB"


def run(args):
    task = os.path.splitext(os.path.basename(args[1]))[0]
    out = args[args.index("--out") + 1]
    device = args[args.index("--device") + 1] if "--device" in args else "cpu"
    if task.startswith("broken"):
        print(f"error: {task}: a fake failure", file=sys.stderr)
        return 1
    gpu = device == "cuda"
    solver = {"backend": "cuda" if gpu else "cpu", "device": CARD if gpu else "cpu", "status": "iteration_limit",
              "iterations": 10 * len(task) + (1 if gpu else 0), "seconds": len(task) / (4.0 if gpu else 1.0),
              "constraint_inf_relative": 0.0}
    result = {"solver": solver, "frames": [{"x": [0.0, 0.0, 0.3]}, {"x": [1.5, 0.0, 0.3]}]}
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "result.json"), "w") as f:
        json.dump(result, f)
    return 3


def report():
    value = {"value": 0.0}
    checks = [{"name": "max_slip", "pass": False}, {"name": "max_penetration", "pass": True}]
    print(json.dumps({"checks": checks, "expectations": [], "floating_base": True, "root_force_residual": value,
                      "root_torque_residual": value, "max_penetration": {"value": 0.002}, "max_slip": {"value": 1.5},
                      "peak_torque": {"ratio": 0.9}, "joint_limit_excursion": value, "gait": []}))
    return 0


def main(argv):
    args = [a for a in argv if a not in ("-q", "-v")]
    if args[:1] == ["run"]:
        return run(args)
    assert args[:1] == ["report"], argv
    return report()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
