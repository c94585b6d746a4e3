#!/usr/bin/env python3
"""The locomotion suite (issue 7): solve every task that states its expected outcome, check the
result against the validity thresholds and the task's `expect` section, and report.

    scripts/run_suite.py [TASK.yaml | DIR]... [--trajopt BIN] [--device cpu|cuda|auto] [--jobs N]
                         [--seeds K] [--out DIR] [--markdown FILE] [--json FILE] [--set KEY=VALUE]...

Without tasks: configs/*.yaml, configs/suite/*.yaml and configs/real/*.yaml that have an `expect` section (tasks on
robots under ../shared are skipped, with a note, where ../shared is absent). For each task it
runs `trajopt run` (and, with --seeds K, K more runs with `--seed 1..K`: perturbed initial
guesses), then `trajopt report --json`, and prints one line per run and a table. A run passes
when every validity threshold and every expectation holds; the task passes when its unperturbed
run passes and, with --seeds, at least 80% of the perturbed ones do. Where a run fails, the table
says why: the solver stalled, constraints left, the body dragging (its root below half its start
height), or which threshold or expectation failed.

Exit code 0 when every task passes, 1 when any fails, 2 on bad usage. Outputs: one folder per run
under --out (default out/suite), summary.json there, and --markdown / --json copies if asked.
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def has_expect(path):
    with open(path) as f:
        return re.search(r"^expect:", f.read(), re.M) is not None


def needs_shared(path):
    with open(path) as f:
        return "shared/robots" in f.read()


def find_tasks(args):
    paths = []
    defaults = [os.path.join(REPO, "configs", d) for d in ("", "suite", "real")]
    for a in args or defaults:
        if os.path.isdir(a):
            paths += sorted(os.path.join(a, f) for f in os.listdir(a) if f.endswith(".yaml"))
        else:
            paths.append(a)
    tasks, skipped = [], []
    shared = os.path.isdir(os.path.join(REPO, "..", "shared", "robots"))
    for p in paths:
        if not has_expect(p):
            continue
        if needs_shared(p) and not shared:
            skipped.append(p)
            continue
        tasks.append(p)
    return tasks, skipped


def run_one(a, task, seed, out_dir, threads):
    cmd = [a.trajopt, "-q", "run", task, "--out", out_dir, "--set", f"solver.threads={threads}"]
    if a.device:
        cmd += ["--device", a.device]
    if seed > 0:
        cmd += ["--seed", str(seed)]
    for s in a.set:
        cmd += ["--set", s]
    t0 = time.monotonic()
    run = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    row = {"task": os.path.splitext(os.path.basename(task))[0], "file": os.path.relpath(task, REPO), "seed": seed,
           "exit_code": run.returncode, "wall_s": round(wall, 2), "dir": out_dir}
    result_path = os.path.join(out_dir, "result.json")
    if run.returncode not in (0, 3) or not os.path.exists(result_path):
        row.update(passed=False, why=f"run failed (exit {run.returncode}): {(run.stderr or run.stdout).strip()[-300:]}")
        return row
    rep = subprocess.run([a.trajopt, "-q", "report", result_path, "--json"], capture_output=True, text=True)
    if rep.returncode != 0:
        row.update(passed=False, why=f"report failed: {rep.stderr.strip()[-300:]}")
        return row
    report = json.loads(rep.stdout)
    with open(result_path) as f:
        result = json.load(f)
    solver = result["solver"]
    frames = result["frames"]
    x0, x1 = frames[0]["x"], frames[-1]["x"]
    failed = [c["name"] for c in report["checks"] + report["expectations"] if not c["pass"]]
    why = []
    if solver.get("status") == "stalled":
        why.append("stalled merit")
    if solver.get("constraint_inf_relative", 0.0) > 1e-3:
        why.append(f"constraint violation left ({solver['constraint_inf_relative']:.2g} mg)")
    if report.get("floating_base") and min(f["x"][2] for f in frames) < 0.5 * x0[2] and x0[2] > 0:
        why.append("body dragging (root below half its start height)")
    why += failed
    row.update(
        passed=not failed,
        why=", ".join(why),
        status=solver.get("status"),
        iterations=solver.get("iterations"),
        solve_s=round(solver.get("seconds", 0.0), 2),
        backend=solver.get("backend"),
        device=solver.get("device"),
        distance_m=round(((x1[0] - x0[0]) ** 2 + (x1[1] - x0[1]) ** 2) ** 0.5, 3),
        residual_force=report["root_force_residual"]["value"],
        residual_torque=report["root_torque_residual"]["value"],
        penetration_m=report["max_penetration"]["value"],
        slip_m_s=report["max_slip"]["value"],
        torque_ratio=report["peak_torque"]["ratio"],
        excursion=report["joint_limit_excursion"]["value"],
        checks={c["name"]: c["pass"] for c in report["checks"] + report["expectations"]},
        gait=[g["loaded"] for g in report["gait"]],
    )
    return row


def markdown(rows, seeds):
    head = ("| task | passed | distance [m] | residual F / T [mg] | penetration [mm] | slip [m/s] | torque / limit "
            "| iterations | solve [s] | failed checks, why |")
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        if r["seed"] != 0:
            continue
        if "distance_m" not in r:
            lines.append(f"| {r['task']} | no | | | | | | | | {r['why']} |")
            continue
        robust = ""
        if seeds:
            mine = [x for x in rows if x["task"] == r["task"] and x["seed"] > 0]
            robust = f" ({sum(x['passed'] for x in mine)}/{len(mine)} perturbed)"
        lines.append(
            f"| {r['task']} | {'yes' if r['passed'] else 'no'}{robust} | {r['distance_m']:.2f} | "
            f"{r['residual_force']:.3f} / {r['residual_torque']:.3f} | {1e3 * r['penetration_m']:.1f} | "
            f"{r['slip_m_s']:.2f} | {r['torque_ratio']:.2f} | {r['iterations']} | {r['solve_s']:.1f} | {r['why']} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tasks", nargs="*")
    ap.add_argument("--trajopt", default=os.path.join(REPO, "build", "apps", "trajopt"))
    ap.add_argument("--device", choices=["cpu", "cuda", "auto"])
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (each gets cores / jobs threads)")
    ap.add_argument("--seeds", type=int, default=0, help="also K perturbed runs per task (--seed 1..K)")
    ap.add_argument("--out", default=os.path.join(os.getcwd(), "out", "suite"))
    ap.add_argument("--markdown")
    ap.add_argument("--json")
    ap.add_argument("--set", action="append", default=[], help="task override for every run")
    a = ap.parse_args()
    if not os.access(a.trajopt, os.X_OK):
        print(f"run_suite: {a.trajopt} is not an executable (build first, or --trajopt)", file=sys.stderr)
        return 2
    tasks, skipped = find_tasks(a.tasks)
    for s in skipped:
        print(f"skipped {os.path.relpath(s, REPO)}: it needs ../shared/robots, which is absent")
    if not tasks:
        print("run_suite: no task with an expect section", file=sys.stderr)
        return 2
    jobs = max(1, a.jobs)
    threads = max(1, (os.cpu_count() or 1) // jobs)
    work = [(t, s) for t in tasks for s in range(0, a.seeds + 1)]
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {}
        for t, s in work:
            name = os.path.splitext(os.path.basename(t))[0]
            out_dir = os.path.join(a.out, name if s == 0 else f"{name}_seed{s}")
            futures[pool.submit(run_one, a, t, s, out_dir, threads)] = (t, s)
        for f in concurrent.futures.as_completed(futures):
            r = f.result()
            rows.append(r)
            print(f"{'pass' if r['passed'] else 'FAIL'} {r['task']} seed {r['seed']}: "
                  f"{r.get('distance_m', '-')} m, {r.get('iterations', '-')} iterations, {r['wall_s']} s"
                  + (f"; {r['why']}" if r["why"] else ""), flush=True)
    rows.sort(key=lambda r: (r["task"], r["seed"]))
    ok = True
    for t in sorted({r["task"] for r in rows}):
        mine = [r for r in rows if r["task"] == t]
        base = [r for r in mine if r["seed"] == 0]
        pert = [r for r in mine if r["seed"] > 0]
        task_ok = bool(base) and base[0]["passed"] and (not pert or sum(r["passed"] for r in pert) >= 0.8 * len(pert))
        ok = ok and task_ok
    table = markdown(rows, a.seeds)
    print("\n" + table)
    os.makedirs(a.out, exist_ok=True)
    summary = {"trajopt": a.trajopt, "device": a.device, "seeds": a.seeds, "runs": rows,
               "skipped": [os.path.relpath(s, REPO) for s in skipped], "all_passed": ok}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(summary, f, indent=1)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(table)
    print("suite: every task passed" if ok else "suite: some tasks failed")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
