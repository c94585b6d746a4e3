"""Worker slots and which variant runs on which.

A worker is one process slot bound either to one GPU (CUDA_VISIBLE_DEVICES set to that GPU
alone) or to a slice of the CPU cores (its affinity, and solver.threads = the slice's size).
With GPUs visible there is one worker per GPU; otherwise one per `threads` cores.

`Schedule` is the assignment, free of processes so that it can be tested by itself: the
variants are dealt round-robin, so worker counts differ by at most one; a worker whose own
list is empty takes from the end of the longest list (keeps every slot busy when run times
differ); a variant that fails on a GPU is retried on a GPU it has not run on, and a GPU with
`gpu_failure_limit` failures in a row is retired and its list dealt to the others.
"""
import os
import re
import shutil
import subprocess
from collections import deque
from dataclasses import dataclass, field

_GPU_ID = re.compile(r"^(\d+|GPU-[0-9A-Za-z-]+|MIG-[0-9A-Za-z/-]+)$")


def visible_gpus(env=None):
    """The GPUs a process may use: CUDA_VISIBLE_DEVICES when set (as CUDA reads it: entries up
    to the first invalid one, so '' and '-1' mean none), else the GPUs `nvidia-smi -L` lists."""
    env = os.environ if env is None else env
    cvd = env.get("CUDA_VISIBLE_DEVICES")
    if cvd is not None:
        ids = []
        for entry in cvd.split(","):
            entry = entry.strip()
            if not _GPU_ID.match(entry):
                break
            ids.append(entry)
        return ids
    smi = shutil.which("nvidia-smi", path=env.get("PATH"))
    if not smi:
        return []
    try:
        out = subprocess.run([smi, "-L"], capture_output=True, text=True, timeout=30, check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [m.group(1) for m in re.finditer(r"^GPU (\d+):", out, re.M)]


def usable_cores():
    return sorted(os.sched_getaffinity(0))


@dataclass
class Worker:
    index: int
    name: str                 # "gpu0", "cpu1": recorded in variant.json and summary.csv
    gpu: str = None           # the CUDA_VISIBLE_DEVICES value, or None for a CPU worker
    cores: list = field(default_factory=list)  # CPU affinity; empty = not pinned
    threads: int = 1          # solver.threads for its variants


def make_workers(gpus, cores, workers="auto", threads="auto", device="auto"):
    """The worker slots: one per GPU when GPUs are given and device is not 'cpu', else one per
    `threads` cores; `workers` (a number) overrides the count (GPUs are then shared round-robin)."""
    ncores = max(1, len(cores))
    if gpus and device != "cpu":
        n = len(gpus) if workers == "auto" else workers
        t = max(1, ncores // n) if threads == "auto" else threads
        out = []
        for i in range(n):
            pinned = cores[i * t:(i + 1) * t] if n * t <= ncores else []
            gpu = gpus[i % len(gpus)]
            out.append(Worker(index=i, name=f"gpu{gpu}" if n <= len(gpus) else f"gpu{gpu}.{i}", gpu=gpu,
                              cores=list(pinned), threads=t))
        return out
    if workers == "auto":
        t = 1 if threads == "auto" else threads
        n = max(1, ncores // t)
    else:
        n = workers
        t = max(1, ncores // n) if threads == "auto" else threads
    return [Worker(index=i, name=f"cpu{i}", cores=list(cores[i * t:(i + 1) * t]) if n * t <= ncores else [], threads=t)
            for i in range(n)]


def deal_evenly(items, n):
    """Round-robin: list k gets items k, k+n, k+2n, ...; sizes differ by at most one."""
    lists = [[] for _ in range(n)]
    for i, item in enumerate(items):
        lists[i % n].append(item)
    return lists


class Schedule:
    """Which worker runs which variant next; see the module comment."""

    def __init__(self, names, workers, retries=1, gpu_failure_limit=2, steal=True):
        self.workers = workers
        self.queues = [deque(q) for q in deal_evenly(list(names), len(workers))]
        self.planned = {w.index: list(q) for w, q in zip(workers, self.queues)}  # the initial deal
        self.retries = retries
        self.gpu_failure_limit = gpu_failure_limit
        self.steal = steal
        self.tried = {}            # variant -> set of worker indices it ran on
        self.failures_in_row = [0] * len(workers)
        self.retired = set()
        self.log = []              # human-readable decisions (retries, retirements)

    def active(self):
        return [w for w in self.workers if w.index not in self.retired]

    def remaining(self):
        return sum(len(q) for q in self.queues)

    def next_for(self, w):
        """The next variant for worker index w, or None when there is nothing it may run."""
        if w in self.retired:
            return None
        q = self.queues[w]
        for _ in range(len(q)):
            name = q.popleft()
            if w not in self.tried.get(name, ()):
                self.tried.setdefault(name, set()).add(w)
                return name
            q.append(name)  # it failed here before: leave it for another worker
        if not self.steal:
            return None
        for other in sorted(range(len(self.queues)), key=lambda i: -len(self.queues[i])):
            if other == w:
                continue
            oq = self.queues[other]
            for i in range(len(oq) - 1, -1, -1):
                name = oq[i]
                if w not in self.tried.get(name, ()):
                    del oq[i]
                    self.tried.setdefault(name, set()).add(w)
                    return name
        return None

    def succeeded(self, w, name):
        self.failures_in_row[w] = 0

    def failed(self, w, name, retryable):
        """A variant failed on worker w; returns the worker index it will be retried on, or None.

        Only GPU workers retry, and only failures that may be the GPU's (not bad input): on
        CPU cores a failure is the variant's own and would only repeat."""
        worker = self.workers[w]
        if worker.gpu is None or not retryable:
            return None
        self.failures_in_row[w] += 1
        if self.failures_in_row[w] >= self.gpu_failure_limit and len(self.active()) > 1:
            self.retired.add(w)
            moved = list(self.queues[w])
            self.queues[w].clear()
            others = [x.index for x in self.active()]
            for i, n in enumerate(moved):
                self.queues[others[i % len(others)]].append(n)
            self.log.append(f"{worker.name}: {self.failures_in_row[w]} failures in a row: retired; "
                            f"its {len(moved)} queued variants go to the other workers")
        if len(self.tried.get(name, ())) > self.retries:
            return None
        candidates = [x.index for x in self.active() if x.gpu is not None and x.index not in self.tried.get(name, ())]
        if not candidates:
            return None
        target = min(candidates, key=lambda i: len(self.queues[i]))
        self.queues[target].appendleft(name)
        self.log.append(f"{name}: failed on {worker.name}, retried on {self.workers[target].name}")
        return target
