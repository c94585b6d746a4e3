"""A sweep as a Slurm job array: `submit` writes the chunk list and a job script and calls
`sbatch --array`; each array task runs its chunk of variants through the local runner with the
CPUs and GPUs Slurm gave it; `gather` (summary.write) builds summary.csv afterwards. Slurm does
all the distribution; the output folder must be on a file system the nodes share."""
import os
import shlex
import subprocess
import sys
import time

from . import records
from .local_runner import pending_variants, run_plan
from .workers import make_workers, usable_cores, visible_gpus
from .yaml_marks import SweepError

SWEEP_SCRIPT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "sweep")


def sbatch_args(sweep, sub_dir, n_tasks, extra=()):
    s = sweep.slurm
    array = f"0-{n_tasks - 1}" + (f"%{s.max_parallel}" if s.max_parallel else "")
    args = [f"--array={array}", f"--job-name=sweep-{sweep.name}", f"--output={sub_dir}/logs/%A_%a.out",
            f"--cpus-per-task={s.cpus_per_task}", "--ntasks=1"]
    for opt, value in (("partition", s.partition), ("time", s.time), ("mem", s.mem), ("account", s.account),
                       ("qos", s.qos), ("constraint", s.constraint)):
        if value:
            args.append(f"--{opt}={value}")
    if s.gpus:
        args.append(f"--gres=gpu:{s.gpus}")
    return args + list(s.extra_args) + list(extra)


def submit(sweep, plan, out, force=False, wait=False, chunk=None, extra_args=(), log=print):
    """Submit the variants that are not complete; returns (job id or None, sbatch's exit code)."""
    todo = pending_variants(plan, out, force)
    if not todo:
        log(f"all {len(plan['variants'])} variants are complete: nothing to submit")
        return None, 0
    chunk = chunk or sweep.slurm.chunk
    names = [v["name"] for v in todo]
    chunks = [names[i:i + chunk] for i in range(0, len(names), chunk)]
    sub_dir = os.path.join(out, "slurm", time.strftime("%Y%m%d-%H%M%S") + f"-{os.getpid()}")
    os.makedirs(os.path.join(sub_dir, "logs"))
    records.write_json_atomic(os.path.join(sub_dir, "chunks.json"), {
        "out": os.path.abspath(out), "chunks": chunks, "force": force, "threads": sweep.slurm.cpus_per_task,
        "gpus": sweep.slurm.gpus, "retries": sweep.local.retries, "gpu_failure_limit": sweep.local.gpu_failure_limit})
    script = os.path.join(sub_dir, "job.sh")
    with open(script, "w", encoding="utf-8") as f:
        f.write("#!/bin/bash\n# One array task of the sweep '%s': written by scripts/sweep submit.\nset -eu\n" % sweep.name)
        f.write(f"exec {shlex.quote(sys.executable)} {shlex.quote(SWEEP_SCRIPT)} slurm-task "
                f"{shlex.quote(os.path.join(sub_dir, 'chunks.json'))} \"$SLURM_ARRAY_TASK_ID\"\n")
    os.chmod(script, 0o755)
    cmd = ["sbatch", "--parsable"] + (["--wait"] if wait else []) + sbatch_args(sweep, sub_dir, len(chunks), extra_args)
    cmd.append(script)
    log(f"{len(todo)} variants in {len(chunks)} array tasks: {shlex.join(cmd)}")
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    except FileNotFoundError:
        raise SweepError("sbatch not found: submitting needs Slurm's client commands (Debian: slurm-client)") from None
    job = p.stdout.strip().split(";")[0].splitlines()[0] if p.stdout.strip() else None
    if job is None:
        raise SweepError(f"sbatch failed (exit code {p.returncode}): {p.stderr.strip()}")
    with open(os.path.join(sub_dir, "job_id"), "w", encoding="utf-8") as f:
        f.write(job + "\n")
    log(f"submitted job array {job}; logs in {sub_dir}/logs" + ("" if wait else "; when it ends: scripts/sweep gather " + out))
    if p.stderr.strip():
        log(p.stderr.strip())
    return job, p.returncode


def slurm_task(chunks_file, index, log):
    """One array task: its chunk's variants, one worker per allocated GPU, else one worker on the
    allocated CPUs with solver.threads = --cpus-per-task."""
    spec = records.read_json(chunks_file)
    if not isinstance(spec, dict):
        raise SweepError(f"cannot read {chunks_file}")
    out = spec["out"]
    plan = records.read_json(records.sweep_json(out))
    if not 0 <= index < len(spec["chunks"]):
        raise SweepError(f"array index {index} is out of range: {chunks_file} has {len(spec['chunks'])} chunks")
    mine = set(spec["chunks"][index])
    variants = [v for v in pending_variants(plan, out, spec["force"]) if v["name"] in mine]
    threads = int(os.environ.get("SLURM_CPUS_PER_TASK", spec["threads"]))
    gpus = visible_gpus() if spec["gpus"] else []
    workers = make_workers(gpus, usable_cores(), workers="auto" if gpus else 1, threads=threads)
    job = f"{os.environ.get('SLURM_ARRAY_JOB_ID', os.environ.get('SLURM_JOB_ID', 'job'))}_{index}"
    for w in workers:
        w.cores = []  # Slurm binds the task's CPUs; two tasks on one node must not pin the same cores
        w.name = f"slurm{job}:{w.name}"
    log(f"array task {index}: {len(variants)} of its {len(mine)} variants to run")
    code, _ = run_plan(plan, out, plan["trajopt"], workers, variants=variants, retries=spec["retries"],
                       gpu_failure_limit=spec["gpu_failure_limit"], write_summary=False, log=log)
    return code
