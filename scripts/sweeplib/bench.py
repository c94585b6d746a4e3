"""`sweep bench`: the sweep runner's throughput against running the same variants one at a
time, each alone on the machine (what a user gets with a shell loop of `trajopt run`).

Every pass writes to its own folder under OUT/bench/ and runs every variant (no resume); the
objectives of every pass must be the same doubles (the solver is deterministic whatever its
thread count), and the base task must not change meanwhile, so the comparison is of like with like.
A measurement, not a test: docs/performance.md records its figures."""
import json
import os
import shutil
import subprocess
import time

from . import records, summary
from .local_runner import run_plan
from .trajopt_run import trajopt_command
from .workers import Worker
from .yaml_marks import SweepError


def _single_pass(plan, trajopt, folder, threads, log):
    """Every variant alone, one after the other, with solver.threads = threads."""
    os.makedirs(folder)
    alone = Worker(index=0, name="alone", threads=threads)
    log(f"{len(plan['variants'])} variants one at a time (solver.threads={threads})")
    runs = {}
    for v in plan["variants"]:
        out = os.path.join(folder, v["name"])
        t0 = time.monotonic()
        p = subprocess.run(trajopt_command(trajopt, plan, v, alone, out), stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, check=False)
        result = records.read_json(os.path.join(out, "result.json")) or {}
        runs[v["name"]] = {"wall_time": time.monotonic() - t0, "exit_code": p.returncode,
                           "objective": result.get("solver", {}).get("objective")}
    return runs


def bench(plan, out, trajopt, workers, single_threads, log):
    """single_threads: the solver.threads of each one-at-a-time pass (0 = all cores). The
    passes run in the order: first single pass, the sweep, the other single passes."""
    base = os.path.join(out, "bench")
    shutil.rmtree(base, ignore_errors=True)
    sweep_out = os.path.join(base, "sweep")
    singles = {}
    n = len(plan["variants"])
    order = [("single", single_threads[0]), ("sweep", None)] + [("single", t) for t in single_threads[1:]]
    t_sweep, code = None, None
    for kind, threads in order:
        if kind == "single":
            singles[threads] = _single_pass(plan, trajopt, os.path.join(base, f"single-threads{threads}"), threads, log)
            continue
        log(f"the same variants through the runner: {len(workers)} workers, solver.threads={workers[0].threads}")
        os.makedirs(sweep_out)
        records.write_json_atomic(records.sweep_json(sweep_out), plan)
        t0 = time.monotonic()
        code, _ = run_plan(plan, sweep_out, trajopt, workers, force=True, progress=False, log=log)
        t_sweep = time.monotonic() - t0
    rows = {r["variant"]: r for r in summary.read(records.summary_csv(sweep_out))}
    if records.file_sha256(plan["base"]) != plan["base_sha256"]:
        raise SweepError(f"the base task {plan['base']} changed during the benchmark: its figures compare different tasks")
    busy = sum(float(r["wall_time"]) for r in rows.values() if r["wall_time"])
    report = {"variants": n, "workers": len(workers), "threads_per_worker": workers[0].threads, "sweep_wall_s": t_sweep,
              "variants_per_minute_sweep": 60 * n / t_sweep, "sweep_exit_code": code,
              "mean_variant_s_in_sweep": busy / n,
              # the share of the sweep's wall time x workers during which a slot had a variant running
              "slot_occupancy": busy / (len(workers) * t_sweep),
              "single": {}, "load_average_at_end": os.getloadavg()}
    for threads, runs in singles.items():
        total = sum(r["wall_time"] for r in runs.values())
        mismatched = [name for name, r in runs.items() if r["objective"] is None or rows[name]["objective"] == ""
                      or float(rows[name]["objective"]) != r["objective"]]
        report["single"][str(threads)] = {"sum_s": total, "variants_per_minute": 60 * n / total,
                                          "speedup_of_sweep": total / t_sweep, "objective_mismatches": mismatched}
    records.write_json_atomic(os.path.join(base, "bench.json"), report)
    print(json.dumps(report, indent=1))
    return report
