"""Run a plan's variants on this machine, one `trajopt run` per worker slot at a time.

Resumable: variants whose results are complete are skipped. Ctrl-C (SIGINT) or SIGTERM stops
starting variants and passes SIGINT on to the running ones; each stops within an iteration
and its work folder is deleted, so finished variants stay as they are and no half-written
folder remains. A second Ctrl-C kills the running ones at once.
"""
import contextlib
import fcntl
import os
import shutil
import signal
import sys
import time

from . import records, summary, trajopt_run
from .workers import Schedule
from .yaml_marks import SweepError

POLL_S = 0.05


def wait_for_a_child(pids):
    """Block until some child process has ended, without reaping it (Popen.poll does that), so
    a slot is refilled at once. A child that is not one of `pids` is reaped here, so that it
    cannot wake us forever. Falls back to a short sleep where waitid is missing."""
    try:
        info = os.waitid(os.P_ALL, 0, os.WEXITED | os.WNOWAIT)
        if info is not None and info.si_pid not in pids:
            os.waitpid(info.si_pid, 0)
    except (AttributeError, ChildProcessError):
        time.sleep(POLL_S)


class Progress:
    """One line on stderr: rewritten in place on a terminal, one line per finished variant otherwise."""

    def __init__(self, total, skipped, stream=sys.stderr, enabled=True):
        self.total, self.skipped = total, skipped
        self.stream, self.enabled = stream, enabled
        self.tty = enabled and stream.isatty()
        self.t0 = time.monotonic()
        self.counts = {}

    def line(self, running):
        done = sum(self.counts.values())
        todo = self.total - self.skipped
        el = time.monotonic() - self.t0
        eta = f", about {el / done * (todo - done):.0f} s left" if done and todo > done else ""
        parts = ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in sorted(self.counts.items()))
        skip = f"{self.skipped} complete before, " if self.skipped else ""
        return f"sweep: {skip}{done}/{todo} run ({parts or 'none yet'}), {running} running; {el:.0f} s{eta}"

    def update(self, status, name, running):
        self.counts[status] = self.counts.get(status, 0) + 1
        if not self.enabled:
            return
        if self.tty:
            self.stream.write("\r\033[K" + self.line(running))
        else:
            self.stream.write(f"{name}: {status.replace('_', ' ')}\n" + self.line(running) + "\n")
        self.stream.flush()

    def done(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


@contextlib.contextmanager
def exclusive(out):
    """One local runner per output folder: a second one would run the same variants. Work
    folders left by a runner that was killed outright are deleted once the lock is ours."""
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, ".lock"), "w", encoding="utf-8") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SweepError(f"another scripts/sweep run is running in {out}") from None
        shutil.rmtree(os.path.join(out, ".work"), ignore_errors=True)
        yield


def pending_variants(plan, out, force=False):
    return [v for v in plan["variants"] if force or not records.is_complete(out, v, plan["base_sha256"])]


def run_plan(plan, out, trajopt, workers, variants=None, force=False, retries=1, gpu_failure_limit=2,
             device=None, write_summary=True, progress=True, log=None):
    """Run the variants (default: all of the plan's that are not complete). Returns
    (exit code, status counts): 0 all ran, 3 some failed, 130 interrupted."""
    log = log or (lambda msg: print(f"sweep: {msg}", file=sys.stderr, flush=True))
    todo = pending_variants(plan, out, force) if variants is None else variants
    by_name = {v["name"]: v for v in todo}
    skipped = len(plan["variants"]) - len(todo) if variants is None else 0
    sched = Schedule([v["name"] for v in todo], workers, retries=retries, gpu_failure_limit=gpu_failure_limit)
    prog = Progress(len(plan["variants"]) if variants is None else len(todo), skipped, enabled=progress)
    running = {}        # worker index -> trajopt_run.Running
    attempts = {}       # variant name -> list of attempt entries
    finished = {}       # variant name -> final status
    interrupted = set()
    state = {"signals": 0}
    if todo:
        log(f"{len(todo)} variants to run on {len(workers)} workers "
            f"({', '.join(w.name for w in workers)}; solver.threads={workers[0].threads})"
            + (f"; {skipped} complete already" if skipped else ""))
    else:
        log(f"nothing to run: all {skipped} variants are complete" if skipped else "nothing to run")

    def on_signal(signum, frame):
        state["signals"] += 1
        for r in running.values():
            try:  # the first asks trajopt to stop cleanly; the second does not wait
                r.proc.send_signal(signal.SIGINT if state["signals"] == 1 else signal.SIGKILL)
            except ProcessLookupError:
                pass

    old_int = signal.signal(signal.SIGINT, on_signal)
    old_term = signal.signal(signal.SIGTERM, on_signal)
    decisions = 0
    try:
        while True:
            if not state["signals"]:
                for w in sched.active():
                    if w.index in running:
                        continue
                    name = sched.next_for(w.index)
                    if name is not None:
                        running[w.index] = trajopt_run.start(trajopt, plan, by_name[name], w, out, device)
            if not running:
                break
            wait_for_a_child({r.proc.pid for r in running.values()})
            for wi, r in list(running.items()):
                if r.proc.poll() is None:
                    continue
                del running[wi]
                name = r.variant["name"]
                status, attempt = trajopt_run.ended(r, bool(state["signals"]))
                if attempt["status"] == "failed":
                    attempt["log_tail"] = trajopt_run.log_tail(out, r)
                attempts.setdefault(name, []).append(attempt)
                if status == "interrupted":
                    trajopt_run.discard(out, r)
                    interrupted.add(name)
                    continue
                if status == "failed" and not state["signals"]:
                    retry_on = sched.failed(wi, name, retryable=True)
                    for msg in sched.log[decisions:]:
                        log(msg)
                    decisions = len(sched.log)
                    if retry_on is not None:
                        trajopt_run.discard(out, r)
                        continue
                elif status in records.COMPLETE:
                    sched.succeeded(wi, name)
                trajopt_run.publish(out, plan, r, status, attempts[name])
                finished[name] = status
                prog.update(status, name, len(running))
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)
        for r in running.values():  # only after an exception: do not leave children behind
            r.proc.kill()
            r.proc.wait()
            r.log.close()
            trajopt_run.discard(out, r)
        prog.done()
        try:
            os.rmdir(os.path.join(out, ".work"))  # only when empty
        except OSError:
            pass
    if not state["signals"] and sched.remaining():
        log(f"warning: {sched.remaining()} variants were left with no worker that had not failed on them; "
            "they stay pending (run again to retry them)")
    counts = {}
    for s in finished.values():
        counts[s] = counts.get(s, 0) + 1
    if write_summary:
        summary.write(plan, out, {n: "interrupted" for n in interrupted}, warn=lambda m: log(f"warning: {m}"))
    if state["signals"]:
        log(f"interrupted: {len(finished)} variants finished in this run are kept, {len(interrupted)} stopped ones "
            "were discarded; run the same command again to resume")
        return 130, counts
    failed = sum(n for s, n in counts.items() if s not in records.COMPLETE)
    return (3 if failed else 0), counts
