#!/usr/bin/env python3
"""The locomotion suite (issue 7): solve every task that states its expected outcome, check the
result against the validity thresholds and the task's `expect` section, and report.

    scripts/run_suite.py [TASK.yaml | DIR]... [--trajopt BIN] [--device cpu|cuda|auto] [--jobs N]
                         [--seeds K [--first-seed S]] [--out DIR] [--markdown FILE] [--json FILE] [--set KEY=VALUE]...
                         [--gpu-summary FILE]...

Without tasks: configs/*.yaml, configs/suite/*.yaml and configs/real/*.yaml that have an `expect` section (tasks on
robots under ../shared are skipped, with a note, where ../shared is absent). For each task it
runs `trajopt run` (and, with --seeds K, K more runs with `--seed 1..K`: perturbed initial
guesses; --first-seed S makes them S..S+K-1, to extend an earlier robustness run), then
`trajopt report --json`, and prints one line per run and a table. A run passes
when every validity threshold and every expectation holds; the task passes when its unperturbed
run passes and, with --seeds, at least 80% of the perturbed ones do. Where a run fails, the table
says why: the solver stalled, constraints left, the body dragging (its root below half its start
height), or which threshold or expectation failed.

Exit code 0 when every task passes, 1 when any fails, 2 on bad usage. Outputs: one folder per run
under --out (default out/suite), summary.json there, and --markdown / --json copies if asked.
summary.json is rewritten after every run ("complete": false until the last), so that a suite cut
short by a time limit leaves the runs it finished. It records when the suite started ("date"),
the processor, cores and --jobs, and per run the backend and its device ("backend": "cpu" or
"cuda", "device": "cpu" or the card's name, from result.json's solver section).

--gpu-summary FILE (repeatable) adds a column "GPU s (iterations)" to the table: per task, the
solver's seconds and iterations of its unperturbed run in FILE, a summary.json of
`run_suite.py --device cuda` written on a GPU machine (a later FILE's run of a task replaces an
earlier one's; "-" where no FILE has the task), and a line above the table that names the card
and the date of its run. merge_gpu_column() does the same to a table already written
(scripts/update_results.py --gpu-only).
"""
import argparse
import concurrent.futures
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
GPU_COLUMN = "GPU s (iterations)"
GPU_LINE = "GPU column: "


def processor():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown processor"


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
    with open(result_path) as f:
        result = json.load(f)
    solver = result["solver"]
    row.update(backend=solver.get("backend"), device=solver.get("device"))  # device: "cpu" or the GPU's name
    rep = subprocess.run([a.trajopt, "-q", "report", result_path, "--json"], capture_output=True, text=True)
    if rep.returncode != 0:
        row.update(passed=False, why=f"report failed: {rep.stderr.strip()[-300:]}")
        return row
    report = json.loads(rep.stdout)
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


def read_gpu_summaries(paths):
    """The unperturbed runs of summary.json files written by `run_suite.py --device cuda`, as
    {"runs": {task: run}, "line": the line naming the card(s) and the date(s)}. A later file's run of
    a task replaces an earlier one's. ValueError when a file holds a run on another backend (a CPU
    summary) or no CUDA run at all."""
    runs, cards, dates, jobs, partial = {}, set(), set(), set(), False
    for path in paths:
        with open(path) as f:
            summary = json.load(f)
        stamp = summary.get("date") or datetime.datetime.fromtimestamp(os.path.getmtime(path)).isoformat()
        dates.add(stamp[:10])
        jobs.add(summary.get("jobs"))
        partial = partial or summary.get("complete") is False
        for r in summary.get("runs", []):
            if r.get("seed", 0) != 0:
                continue
            if r.get("backend") not in (None, "cuda"):  # None: the run failed before its result
                raise ValueError(f"{path}: {r['task']} ran on the {r['backend']} backend: not a GPU summary")
            if r.get("device"):
                cards.add(r["device"])
            runs[r["task"]] = r
    if not cards:
        raise ValueError(f"no run on a GPU in {', '.join(paths)}")
    at_a_time = ""
    if len(jobs) == 1 and None not in jobs:
        n = jobs.pop()
        at_a_time = ", one run at a time" if n == 1 else f", {n} runs at a time"
    line = (f"{GPU_LINE}{' / '.join(sorted(cards))}, run of {', '.join(sorted(dates))} (`scripts/run_suite.py "
            f"--device cuda`{at_a_time}{', cut short by its time limit' if partial else ''}): solve seconds "
            "(iterations), as in the CPU's columns; - where that run has no such task.")
    return {"runs": runs, "line": line}


def gpu_cell(run):
    if run is None:
        return "-"
    if run.get("iterations") is None:
        return f"failed (exit {run.get('exit_code')})"
    return f"{run['solve_s']:.1f} ({run['iterations']})"


def nth_pipe(line, n):
    pos = -1
    for _ in range(n + 1):
        pos = line.index("|", pos + 1)
    return pos


def set_cell(line, idx, text, insert):
    """The table row with its cell idx (from 0) replaced by text, or text inserted before it; the
    rest of the row is kept as it was (a last cell may hold '|')."""
    start = nth_pipe(line, idx)
    if insert:
        return line[:start + 1] + f" {text} |" + line[start + 1:]
    return line[:start + 1] + f" {text} " + line[nth_pipe(line, idx + 1):]


def drop_gpu_line(lines):
    """lines without a GPU line left by an earlier merge (and the blank line after it)."""
    out, skip_blank = [], False
    for l in lines:
        if l.startswith(GPU_LINE):
            skip_blank = True
            continue
        if not (skip_blank and not l.strip()):
            out.append(l)
        skip_blank = False
    return out


def merge_gpu_column(text, gpu):
    """text (markdown holding a suite table, the first whose header starts "| task | passed |") with
    the GPU column inserted before "failed checks, why" or, where it is there already, replaced,
    filled from gpu (read_gpu_summaries) by the task name in the first column, and gpu's line
    above the table in place of any earlier one. None when text holds no suite table."""
    lines = drop_gpu_line(text.split("\n"))
    head = next((i for i, l in enumerate(lines) if l.startswith("| task | passed |")), None)
    if head is None:
        return None
    cells = [c.strip() for c in lines[head].strip().strip("|").split("|")]
    insert = GPU_COLUMN not in cells
    if not insert:
        idx = cells.index(GPU_COLUMN)
    else:
        idx = cells.index("failed checks, why") if "failed checks, why" in cells else len(cells)
    lines[head] = set_cell(lines[head], idx, GPU_COLUMN, insert)
    lines[head + 1] = "|" + "---|" * (len(cells) + insert)
    row = head + 2
    while row < len(lines) and lines[row].startswith("|"):
        task = lines[row][1:].split("|", 1)[0].strip()
        lines[row] = set_cell(lines[row], idx, gpu_cell(gpu["runs"].get(task)), insert)
        row += 1
    lines[head:head] = [gpu["line"], ""]
    return "\n".join(lines)


def markdown(rows, seeds, gpu=None):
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
    table = "\n".join(lines) + "\n"
    return merge_gpu_column(table, gpu) if gpu else table


def write_summary(path, summary):
    """Written to a temporary file first, so that a suite killed meanwhile leaves the previous summary whole."""
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tasks", nargs="*")
    ap.add_argument("--trajopt", default=os.path.join(REPO, "build", "apps", "trajopt"))
    ap.add_argument("--device", choices=["cpu", "cuda", "auto"])
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (each gets cores / jobs threads)")
    ap.add_argument("--seeds", type=int, default=0, help="also K perturbed runs per task (--seed 1..K)")
    ap.add_argument("--first-seed", type=int, default=1, metavar="S",
                    help="the perturbed runs' first seed (default 1): --seed S..S+K-1")
    ap.add_argument("--out", default=os.path.join(os.getcwd(), "out", "suite"))
    ap.add_argument("--markdown")
    ap.add_argument("--json")
    ap.add_argument("--set", action="append", default=[], help="task override for every run")
    ap.add_argument("--gpu-summary", action="append", default=[], metavar="FILE",
                    help="summary.json of a `run_suite.py --device cuda` run: adds its column to the table (repeatable)")
    a = ap.parse_args()
    if not os.access(a.trajopt, os.X_OK):
        print(f"run_suite: {a.trajopt} is not an executable (build first, or --trajopt)", file=sys.stderr)
        return 2
    try:
        gpu = read_gpu_summaries(a.gpu_summary) if a.gpu_summary else None
    except (OSError, ValueError, KeyError) as e:
        print(f"run_suite: --gpu-summary: {e}", file=sys.stderr)
        return 2
    tasks, skipped = find_tasks(a.tasks)
    for s in skipped:
        print(f"skipped {os.path.relpath(s, REPO)}: it needs ../shared/robots, which is absent")
    if not tasks:
        print("run_suite: no task with an expect section", file=sys.stderr)
        return 2
    if a.first_seed < 1:
        print("run_suite: --first-seed must be at least 1 (seed 0 is the unperturbed run)", file=sys.stderr)
        return 2
    jobs = max(1, a.jobs)
    threads = max(1, (os.cpu_count() or 1) // jobs)
    seeds = [0] + list(range(a.first_seed, a.first_seed + a.seeds))
    work = [(t, s) for t in tasks for s in seeds]
    rows = []
    os.makedirs(a.out, exist_ok=True)
    summary = {"trajopt": a.trajopt, "device": a.device, "seeds": a.seeds, "first_seed": a.first_seed, "jobs": jobs,
               "date": datetime.datetime.now().isoformat(timespec="seconds"), "processor": processor(),
               "cores": os.cpu_count(), "complete": False, "runs": rows,
               "skipped": [os.path.relpath(s, REPO) for s in skipped], "all_passed": None}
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
            write_summary(os.path.join(a.out, "summary.json"), summary)
    ok = True
    for t in sorted({r["task"] for r in rows}):
        mine = [r for r in rows if r["task"] == t]
        base = [r for r in mine if r["seed"] == 0]
        pert = [r for r in mine if r["seed"] > 0]
        task_ok = bool(base) and base[0]["passed"] and (not pert or sum(r["passed"] for r in pert) >= 0.8 * len(pert))
        ok = ok and task_ok
    table = markdown(rows, a.seeds, gpu)
    print("\n" + table)
    summary.update(complete=True, all_passed=ok)
    write_summary(os.path.join(a.out, "summary.json"), summary)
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
