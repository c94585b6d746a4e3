"""One variant as one `trajopt run` process: start it in its work folder on a worker, and when
it ends turn its exit code into a status, write variant.json and publish the folder."""
import datetime
import os
import shutil
import signal
import socket
import subprocess
import time
from dataclasses import dataclass

from . import records

# trajopt's exit codes (apps/exit_codes.hpp) -> variant status
STATUS_BY_EXIT = {0: "converged", 3: "not_converged", 2: "bad_input", 130: "interrupted"}


def status_of(returncode, stopping):
    if returncode < 0:  # killed by a signal
        return "interrupted" if stopping or -returncode in (signal.SIGINT, signal.SIGTERM) else "failed"
    return STATUS_BY_EXIT.get(returncode, "failed")


def trajopt_command(trajopt, plan, variant, worker, out_folder, device=None):
    cmd = [trajopt, "run", plan["base"]]
    for o in variant["overrides"]:
        cmd += ["--set", o]
    # Every variant writes result.json (the summary reads it); solver threads follow the worker.
    cmd += ["--set", "output.json=true", "--set", f"solver.threads={worker.threads}"]
    if device:
        cmd += ["--device", device]
    cmd += ["--out", out_folder]
    return cmd


@dataclass
class Running:
    variant: dict
    worker: object
    proc: subprocess.Popen
    started: float
    log: object
    command: list


def start(trajopt, plan, variant, worker, out, device=None, env=None):
    work = records.work_dir(out, variant["name"])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cmd = trajopt_command(trajopt, plan, variant, worker, work, device)
    child_env = dict(os.environ if env is None else env)
    if worker.gpu is not None:
        child_env["CUDA_VISIBLE_DEVICES"] = worker.gpu
    log = open(os.path.join(work, "trajopt.log"), "wb")
    cores = worker.cores

    def pin():  # in the child, before exec
        if cores:
            os.sched_setaffinity(0, cores)

    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=child_env,
                            preexec_fn=pin)
    return Running(variant=variant, worker=worker, proc=proc, started=time.monotonic(), log=log, command=cmd)


def ended(run, stopping):
    """After the process ended: its status and the attempt's entry for variant.json."""
    run.log.close()
    wall = time.monotonic() - run.started
    rc = run.proc.returncode
    status = status_of(rc, stopping)
    return status, {"worker": run.worker.name, "gpu": run.worker.gpu, "exit_code": rc, "status": status,
                    "wall_time": wall}


def log_tail(out, run, chars=2000):
    try:
        with open(os.path.join(records.work_dir(out, run.variant["name"]), "trajopt.log"), "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - chars))
            return f.read().decode("utf-8", "replace")
    except OSError:
        return ""


def discard(out, run):
    """An interrupted run (or a failed one that is retried elsewhere) leaves nothing behind."""
    shutil.rmtree(records.work_dir(out, run.variant["name"]), ignore_errors=True)


def publish(out, plan, run, status, attempts):
    """Write the record and move the folder into place: a finished variant, converged or not,
    or failed (then with its log, for a look at what went wrong)."""
    v = run.variant
    last = attempts[-1]
    rec = {
        "name": v["name"], "index": v["index"], "parameters": v["parameters"], "overrides": v["overrides"],
        "base": plan["base"], "base_sha256": plan["base_sha256"], "status": status, "exit_code": last["exit_code"],
        "wall_time": last["wall_time"], "worker": run.worker.name, "gpu": run.worker.gpu, "threads": run.worker.threads,
        "host": socket.gethostname(), "attempts": attempts, "command": run.command,
        "finished": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }
    if os.environ.get("SLURM_JOB_ID"):
        rec["slurm_job"] = f"{os.environ.get('SLURM_ARRAY_JOB_ID', os.environ['SLURM_JOB_ID'])}_" \
                           f"{os.environ.get('SLURM_ARRAY_TASK_ID', '')}"
    records.write_json_atomic(os.path.join(records.work_dir(out, v["name"]), records.RECORD), rec)
    records.publish(out, v["name"])
