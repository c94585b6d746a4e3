"""GPU workers: one per visible GPU, variants dealt evenly, a failing GPU's variants retried on
another. GPUs are faked through the environment (CUDA_VISIBLE_DEVICES, or a fake nvidia-smi on
PATH) and runs use fake_trajopt.py, which records the GPU it was given; a real GPU, where there
is one, is checked for the worker count."""
import collections
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import unittest

import sweep_support as S
from sweeplib import summary
from sweeplib.workers import Schedule, Worker, deal_evenly, make_workers, visible_gpus

HERE = os.path.dirname(os.path.abspath(__file__))


def executable(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR)
    return path


class DetectionTest(unittest.TestCase):
    def test_cuda_visible_devices(self):
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": "0,1,2"}), ["0", "1", "2"])
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": " 3 , 1"}), ["3", "1"])
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": ""}), [])
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": "-1"}), [])
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": "1,-1,2"}), ["1"])  # CUDA stops at an invalid entry
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": "NoDevFiles"}), [])
        self.assertEqual(visible_gpus({"CUDA_VISIBLE_DEVICES": "GPU-8f6c1a2e-1,MIG-ab12/1/0"}),
                         ["GPU-8f6c1a2e-1", "MIG-ab12/1/0"])

    def test_nvidia_smi_when_cuda_visible_devices_is_unset(self):
        with tempfile.TemporaryDirectory() as tmp:
            executable(os.path.join(tmp, "nvidia-smi"), "#!/bin/sh\n"
                       "echo 'GPU 0: NVIDIA H100 80GB HBM3 (UUID: GPU-aaaa)'\n"
                       "echo 'GPU 1: NVIDIA H100 80GB HBM3 (UUID: GPU-bbbb)'\n")
            self.assertEqual(visible_gpus({"PATH": tmp}), ["0", "1"])
            empty = os.path.join(tmp, "empty")
            os.mkdir(empty)
            self.assertEqual(visible_gpus({"PATH": empty}), [])

    def test_the_gpus_of_this_machine(self):
        if "CUDA_VISIBLE_DEVICES" in os.environ or not shutil.which("nvidia-smi"):
            self.skipTest("no nvidia-smi here (or CUDA_VISIBLE_DEVICES is set): the real-GPU count is not checked")
        listed = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, check=True).stdout
        n = sum(line.startswith("GPU ") for line in listed.splitlines())
        workers = make_workers(visible_gpus(), list(range(8)))
        self.assertEqual([w.gpu for w in workers], [str(i) for i in range(n)])


class WorkersTest(unittest.TestCase):
    def test_one_worker_per_gpu(self):
        ws = make_workers(["0", "1", "2"], [0, 1])
        self.assertEqual([(w.name, w.gpu, w.threads) for w in ws], [("gpu0", "0", 1), ("gpu1", "1", 1), ("gpu2", "2", 1)])
        ws = make_workers(["5"], list(range(16)))
        self.assertEqual([(w.name, w.gpu, w.threads, len(w.cores)) for w in ws], [("gpu5", "5", 16, 16)])
        ws = make_workers(["0", "1"], list(range(8)))
        self.assertEqual([w.cores for w in ws], [[0, 1, 2, 3], [4, 5, 6, 7]])  # each its own cores

    def test_cpu_workers(self):
        self.assertEqual([(w.name, w.gpu, w.cores) for w in make_workers([], [0, 1])],
                         [("cpu0", None, [0]), ("cpu1", None, [1])])
        ws = make_workers(["0", "1"], [0, 1, 2, 3], device="cpu")
        self.assertEqual([w.gpu for w in ws], [None] * 4)
        ws = make_workers([], list(range(8)), workers=2)
        self.assertEqual([(w.threads, w.cores) for w in ws], [(4, [0, 1, 2, 3]), (4, [4, 5, 6, 7])])


def gpu_workers(n):
    return [Worker(index=i, name=f"gpu{i}", gpu=str(i)) for i in range(n)]


def simulate(schedule, fails_on):
    """Run a schedule to the end as the runner would, one variant per worker per round;
    returns [(variant, worker, ok)] in order."""
    events = []
    while True:
        progressed = False
        for w in schedule.active():
            name = schedule.next_for(w.index)
            if name is None:
                continue
            progressed = True
            ok = w.index not in fails_on
            events.append((name, w.index, ok))
            schedule.succeeded(w.index, name) if ok else schedule.failed(w.index, name, retryable=True)
        if not progressed:
            return events


class ScheduleTest(unittest.TestCase):
    def test_deal_evenly(self):
        for n in range(1, 6):
            for count in range(0, 14):
                lists = deal_evenly(list(range(count)), n)
                sizes = [len(x) for x in lists]
                self.assertLessEqual(max(sizes) - min(sizes), 1)
                self.assertEqual(sorted(sum(lists, [])), list(range(count)))

    def test_planned_spread_follows_the_gpu_count(self):
        for g in (1, 2, 3, 4, 8):
            s = Schedule([f"v{i}" for i in range(64)], gpu_workers(g))
            sizes = [len(q) for q in s.planned.values()]
            self.assertEqual(len(sizes), g)
            self.assertEqual(sum(sizes), 64)
            self.assertLessEqual(max(sizes) - min(sizes), 1)

    def test_a_failing_gpu_is_retired_and_its_variants_run_elsewhere(self):
        names = [f"v{i}" for i in range(20)]
        s = Schedule(names, gpu_workers(4), retries=1, gpu_failure_limit=2)
        events = simulate(s, fails_on={1})
        ok = [n for n, _, good in events if good]
        self.assertEqual(sorted(ok), sorted(names))          # every variant got a result
        self.assertEqual(len(ok), len(set(ok)))              # once
        on_1 = [n for n, w, _ in events if w == 1]
        self.assertEqual(len(on_1), 2)                       # two failures, then retired
        self.assertEqual(s.retired, {1})
        for n in on_1:
            self.assertTrue(any(m == n and w != 1 and good for m, w, good in events))
        counts = collections.Counter(w for _, w, good in events if good)
        self.assertLessEqual(max(counts.values()) - min(counts.values()), 1)  # the rest still even
        self.assertTrue(any("retired" in line for line in s.log))

    def test_retries_are_bounded_and_go_to_another_gpu(self):
        s = Schedule([f"v{i}" for i in range(6)], gpu_workers(3), retries=1, gpu_failure_limit=100)
        events = simulate(s, fails_on={0, 1, 2})
        per_variant = collections.defaultdict(list)
        for n, w, _ in events:
            per_variant[n].append(w)
        for n, ws in per_variant.items():
            self.assertEqual(len(ws), 2, (n, ws))            # first try + one retry
            self.assertEqual(len(set(ws)), 2, (n, ws))       # on another GPU

    def test_the_last_gpu_is_never_retired(self):
        s = Schedule([f"v{i}" for i in range(4)], gpu_workers(2), retries=1, gpu_failure_limit=1)
        simulate(s, fails_on={0, 1})
        self.assertEqual(len(s.retired), 1)

    def test_cpu_failures_are_not_retried(self):
        ws = [Worker(index=i, name=f"cpu{i}") for i in range(2)]
        s = Schedule(["a", "b"], ws)
        events = simulate(s, fails_on={0})
        self.assertEqual(sorted(n for n, _, _ in events), ["a", "b"])

    def test_an_idle_worker_takes_from_the_longest_list(self):
        s = Schedule([f"v{i}" for i in range(6)], gpu_workers(2))
        self.assertEqual([s.next_for(0) for _ in range(3)], ["v0", "v2", "v4"])
        self.assertEqual(s.next_for(0), "v5")                # worker 1's last one
        self.assertEqual(s.next_for(1), "v1")


class FakeGpuRunTest(unittest.TestCase):
    """scripts/sweep run with faked GPUs and fake_trajopt.py."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.fake = executable(os.path.join(self.tmp.name, "trajopt"),
                               f"#!/bin/sh\nexec {sys.executable} {os.path.join(HERE, 'fake_trajopt.py')} \"$@\"\n")
        self.log = os.path.join(self.tmp.name, "runs.jsonl")
        self.out = os.path.join(self.tmp.name, "out")
        self.sweep = S.small_spider_sweep(self.tmp.name, speeds=3, frictions=3)  # 9 variants

    def run_with(self, gpus, *extra, fail_gpu=None):
        env = {"CUDA_VISIBLE_DEVICES": gpus, "FAKE_TRAJOPT_LOG": self.log}
        if fail_gpu is not None:
            env["FAKE_TRAJOPT_FAIL_GPU"] = fail_gpu
        p = S.run_sweep("run", self.sweep, "--trajopt", self.fake, *extra, env=env)
        runs = []
        if os.path.exists(self.log):
            with open(self.log, encoding="utf-8") as f:
                runs = [S.json.loads(line) for line in f]
        rows = summary.read(os.path.join(self.out, "summary.csv"))
        return p, runs, rows

    def seen_gpu(self, variant):
        return S.read_json(os.path.join(self.out, variant, "result.json"))["fake"]["gpu"]

    def assert_no_overlap_per_gpu(self, runs):
        by_gpu = collections.defaultdict(list)
        for r in runs:
            by_gpu[r["gpu"]].append((r["start"], r["end"]))
        for gpu, spans in by_gpu.items():
            spans.sort()
            for (_, end), (start, _) in zip(spans, spans[1:]):
                self.assertLessEqual(end, start + 1e-3, f"two variants at once on GPU {gpu}")

    def test_three_faked_gpus(self):
        p, runs, rows = self.run_with("0,1,2")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("9 variants to run on 3 workers (gpu0, gpu1, gpu2", p.stderr)
        self.assertEqual([r["status"] for r in rows], ["converged"] * 9)
        seen = collections.Counter(self.seen_gpu(r["variant"]) for r in rows)
        self.assertEqual(set(seen), {"0", "1", "2"})           # each variant saw exactly one GPU
        for r in rows:
            self.assertEqual(r["worker"], "gpu" + self.seen_gpu(r["variant"]))
        self.assertEqual(len(runs), 9)
        self.assert_no_overlap_per_gpu(runs)

    def test_one_gpu(self):
        p, runs, rows = self.run_with("1")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("on 1 workers (gpu1;", p.stderr)
        self.assertEqual({self.seen_gpu(r["variant"]) for r in rows}, {"1"})
        self.assert_no_overlap_per_gpu(runs)

    def test_a_failing_gpu(self):
        p, runs, rows = self.run_with("0,1,2", fail_gpu="1")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual([r["status"] for r in rows], ["converged"] * 9)
        self.assertEqual({self.seen_gpu(r["variant"]) for r in rows}, {"0", "2"})
        failed = [r for r in runs if r["failed"]]
        self.assertEqual(len(failed), 2)                         # gpu_failure_limit, then retired
        self.assertIn("gpu1: 2 failures in a row: retired", p.stderr)
        retried = [r for r in rows if r["attempts"] == "2"]
        self.assertEqual(len(retried), 2)
        for r in retried:
            rec = S.read_json(os.path.join(self.out, r["variant"], "variant.json"))
            self.assertEqual([a["gpu"] for a in rec["attempts"]][0], "1")
            self.assertEqual(rec["attempts"][0]["status"], "failed")
            self.assertIn("CUDA error", rec["attempts"][0]["log_tail"])

    def test_device_cpu_ignores_the_gpus(self):
        p, runs, rows = self.run_with("0,1,2", "--device", "cpu", "--workers", "2")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("on 2 workers (cpu0, cpu1;", p.stderr)
        argv = S.read_json(os.path.join(self.out, rows[0]["variant"], "result.json"))["fake"]["argv"]
        self.assertIn("--device", argv)
        self.assertEqual(argv[argv.index("--device") + 1], "cpu")


if __name__ == "__main__":
    unittest.main()
