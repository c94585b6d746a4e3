"""The `scripts/sweep` command line (docs/sweeps.md)."""
import argparse
import os
import shlex
import shutil
import sys

from . import plan as plan_mod
from . import records, slurm, summary
from .local_runner import exclusive, run_plan
from .sweep_file import read_sweep
from .workers import make_workers, usable_cores, visible_gpus
from .yaml_marks import SweepError

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Exit codes: 0 every variant has a result; 2 bad sweep file or option; 3 some variants failed
# (or, for gather, have no result); 130 interrupted.
EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED = 0, 2, 3, 130


def log(msg):
    print(f"sweep: {msg}", file=sys.stderr, flush=True)


def find_trajopt(given):
    """--trajopt, else $TRAJOPT, else `trajopt` on PATH, else the repository's build/apps/trajopt."""
    for candidate in (given, os.environ.get("TRAJOPT"), shutil.which("trajopt"),
                      os.path.join(REPO_ROOT, "build", "apps", "trajopt")):
        if candidate:
            if os.path.isfile(candidate) and os.access(candidate, os.X_OK):
                return os.path.abspath(candidate)
            if candidate in (given, os.environ.get("TRAJOPT")):
                raise SweepError(f"the trajopt executable '{candidate}' does not exist or is not executable")
    raise SweepError("no trajopt executable: pass --trajopt PATH or set TRAJOPT (build it with scripts/setup.sh)")


def load(args):
    sweep = read_sweep(args.sweep)
    if getattr(args, "out", None):
        sweep.output = os.path.abspath(args.out)
    return sweep


def cmd_list(args):
    sweep = load(args)
    plan = plan_mod.make_plan(sweep, "trajopt")
    print(f"sweep '{sweep.name}': {len(plan['variants'])} variants of {sweep.base}; output {sweep.output}")
    for v in plan["variants"]:
        print(f"{v['index']:5d}  {v['name']}  " + " ".join("--set " + shlex.quote(o) for o in v["overrides"]))
    return EXIT_OK


def cmd_validate(args):
    sweep = load(args)
    trajopt = find_trajopt(args.trajopt)
    plan = plan_mod.make_plan(sweep, trajopt)
    plan_mod.validate(sweep, plan, trajopt, jobs=len(usable_cores()))
    print(f"{args.sweep}: valid ({len(plan['variants'])} variants)")
    return EXIT_OK


def _prepare(args, sweep):
    trajopt = find_trajopt(args.trajopt)
    plan = plan_mod.make_plan(sweep, trajopt)
    if not args.no_validate:
        plan_mod.validate(sweep, plan, trajopt, jobs=len(usable_cores()))
    plan_mod.save_plan(sweep.output, plan)
    return plan, trajopt


def cmd_run(args):
    sweep = load(args)
    opts = sweep.local
    device = args.device or opts.device
    gpus = visible_gpus() if device != "cpu" else []
    workers = make_workers(gpus, usable_cores(), workers=args.workers or opts.workers,
                           threads=args.threads or opts.threads, device=device)
    with exclusive(sweep.output):
        plan, trajopt = _prepare(args, sweep)
        code, _ = run_plan(plan, sweep.output, trajopt, workers, force=args.force, retries=opts.retries,
                           gpu_failure_limit=opts.gpu_failure_limit, device="cpu" if device == "cpu" else None,
                           progress=not args.quiet, log=log)
    log(f"summary: {records.summary_csv(sweep.output)}")
    return code


def cmd_submit(args):
    sweep = load(args)
    plan, _ = _prepare(args, sweep)
    job, rc = slurm.submit(sweep, plan, sweep.output, force=args.force, wait=args.wait, chunk=args.chunk,
                           extra_args=args.sbatch_arg, log=log)
    if not args.wait:
        return EXIT_OK if job or rc == 0 else EXIT_FAILED
    return _gather(plan, sweep.output)


def _gather(plan, out):
    counts = summary.write(plan, out, warn=lambda m: log(f"warning: {m}"))
    log(f"{records.summary_csv(out)}: " + ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in sorted(counts.items())))
    bad = sum(n for k, n in counts.items() if k not in records.COMPLETE)
    return EXIT_FAILED if bad else EXIT_OK


def cmd_gather(args):
    target = args.target
    if os.path.isdir(target):
        out = target
    else:
        sweep = read_sweep(target)
        out = os.path.abspath(args.out) if args.out else sweep.output
    return _gather(plan_mod.load_plan(out), out)


def cmd_bench(args):
    from .bench import bench
    sweep = load(args)
    workers = make_workers([], usable_cores(), workers=args.workers or sweep.local.workers,
                           threads=args.threads or sweep.local.threads, device="cpu")
    with exclusive(sweep.output):
        args.no_validate = True
        plan, trajopt = _prepare(args, sweep)
        report = bench(plan, sweep.output, trajopt, workers, args.single_threads or [1, 0], log)
    same = all(not s["objective_mismatches"] for s in report["single"].values())
    return EXIT_OK if same and report["sweep_exit_code"] == 0 else EXIT_FAILED


def cmd_slurm_task(args):
    return slurm.slurm_task(args.chunks, args.index, log)


def parser():
    p = argparse.ArgumentParser(prog="sweep", description="Run a parameter sweep of trajopt tasks on this machine "
                                "or as a Slurm job array (docs/sweeps.md).")
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp, out=True, trajopt=True):
        sp.add_argument("sweep", help="the sweep file (.yaml)")
        if out:
            sp.add_argument("--out", help="output folder (overrides the sweep file's output)")
        if trajopt:
            sp.add_argument("--trajopt", help="the trajopt executable (default: $TRAJOPT, trajopt on PATH, build/apps/trajopt)")

    sp = sub.add_parser("list", help="print the variants and their --set overrides")
    common(sp, trajopt=False)
    sp.set_defaults(func=cmd_list)

    sp = sub.add_parser("validate", help="check the sweep file and every variant with `trajopt validate`")
    common(sp, out=False)
    sp.set_defaults(func=cmd_validate)

    for name, func, help_ in (("run", cmd_run, "run the variants on this machine"),
                              ("submit", cmd_submit, "submit the variants to Slurm as a job array")):
        sp = sub.add_parser(name, help=help_)
        common(sp)
        sp.add_argument("--force", action="store_true", help="run every variant, also those already complete")
        sp.add_argument("--no-validate", action="store_true", help="skip the `trajopt validate` check of each variant")
        if name == "run":
            sp.add_argument("--workers", type=int, help="number of worker slots (default: one per GPU, else per core)")
            sp.add_argument("--threads", type=int, help="solver threads per variant (default: cores / workers)")
            sp.add_argument("--device", choices=("auto", "cpu"), help="cpu: CPU workers even when GPUs are visible")
            sp.add_argument("-q", "--quiet", action="store_true", help="no progress line")
        else:
            sp.add_argument("--wait", action="store_true", help="wait for the array to end, then gather the summary")
            sp.add_argument("--chunk", type=int, help="variants per array task (default: the sweep file's slurm.chunk)")
            sp.add_argument("--sbatch-arg", action="append", default=[], metavar="ARG",
                            help="an extra sbatch argument, e.g. --sbatch-arg=--partition=debug (repeatable)")
        sp.set_defaults(func=func)

    sp = sub.add_parser("gather", help="write summary.csv from the variant folders (after a Slurm array)")
    sp.add_argument("target", help="the sweep's output folder, or its sweep file")
    sp.add_argument("--out", help="with a sweep file: its output folder, if not the file's")
    sp.set_defaults(func=cmd_gather)

    sp = sub.add_parser("bench", help="time the runner (CPU workers) against running the variants one at a time")
    common(sp)
    sp.add_argument("--workers", type=int, help="worker slots (default: one per core)")
    sp.add_argument("--threads", type=int, help="solver threads per variant in the sweep (default: cores / workers)")
    sp.add_argument("--single-threads", type=int, action="append", metavar="T",
                    help="solver.threads of a one-at-a-time pass, repeatable (0: all cores; default: 1 and 0)")
    sp.set_defaults(func=cmd_bench)

    sp = sub.add_parser("slurm-task", help=argparse.SUPPRESS)  # what a Slurm array task runs
    sp.add_argument("chunks")
    sp.add_argument("index", type=int)
    sp.set_defaults(func=cmd_slurm_task)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    for k in ("workers", "threads", "chunk"):
        if getattr(args, k, None) is not None and getattr(args, k) < 1:
            print(f"sweep: error: --{k} must be >= 1, got {getattr(args, k)}", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        return args.func(args)
    except SweepError as e:
        print(f"sweep: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:  # outside the runner, which handles Ctrl-C itself
        print("sweep: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
