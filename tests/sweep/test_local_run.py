"""A small spider sweep run on this machine: folders and summary, resuming, and Ctrl-C."""
import os
import signal
import subprocess
import tempfile
import time
import unittest

import sweep_support as S
from sweeplib import summary


def variant_dirs(out):
    return sorted(d for d in os.listdir(out) if "=" in d)


def record_stamps(out):
    """variant.json's (inode, mtime) per variant folder: a re-run publishes a new file."""
    stamps = {}
    for d in variant_dirs(out):
        st = os.stat(os.path.join(out, d, "variant.json"))
        stamps[d] = (st.st_ino, st.st_mtime_ns)
    return stamps


class LocalRunTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.out = os.path.join(self.tmp.name, "out")

    def run_sweep(self, path, *extra):
        p = S.run_sweep("run", path, "--trajopt", S.trajopt(), "--workers", "2", *extra)
        return p

    def check_complete_variant(self, name):
        folder = os.path.join(self.out, name)
        rec = S.read_json(os.path.join(folder, "variant.json"))
        result = S.read_json(os.path.join(folder, "result.json"))
        self.assertIn(rec["status"], ("converged", "not_converged"))
        self.assertEqual(rec["exit_code"], {"converged": 0, "not_converged": 3}[rec["status"]])
        self.assertEqual(result["schema_version"], 1)
        self.assertTrue(os.path.isfile(os.path.join(folder, "trajectory.csv")))
        return rec, result

    def test_run_writes_one_folder_per_variant_and_the_summary(self):
        path = S.small_spider_sweep(self.tmp.name)
        p = self.run_sweep(path)
        self.assertEqual(p.returncode, 0, p.stderr)
        names = ["speed=0.25_friction=0.4", "speed=0.25_friction=0.6", "speed=0.25_friction=0.8",
                 "speed=0.5_friction=0.4", "speed=0.5_friction=0.6", "speed=0.5_friction=0.8"]
        self.assertEqual(variant_dirs(self.out), sorted(names))
        self.assertEqual(S.temp_files_under(self.out), [])
        rows = summary.read(os.path.join(self.out, "summary.csv"))
        self.assertEqual([r["variant"] for r in rows], names)
        self.assertEqual(list(rows[0])[:3], ["variant", "speed", "friction"])
        workers = set()
        for r in rows:
            rec, result = self.check_complete_variant(r["variant"])
            s = result["solver"]
            self.assertEqual(r["status"], rec["status"])
            self.assertEqual(int(r["iterations"]), s["iterations"])
            self.assertEqual(float(r["objective"]), s["objective"])
            self.assertEqual(float(r["constraint_inf"]), s["constraint_inf"])
            self.assertEqual(float(r["distance"]), result["frames"][-1]["x"][0])
            self.assertEqual(float(r["torque_cost"]), s["terms"]["torque"])
            self.assertEqual(float(r["speed"]), rec["parameters"]["speed"])
            # the variant's parameters reached the task trajopt solved
            task = result["task"]
            self.assertEqual(task["environment"]["contact"]["friction"], float(r["friction"]))
            self.assertEqual(task["horizon"]["duration"], 0.4)
            self.assertEqual(rec["threads"], 1)
            workers.add(rec["worker"])
        self.assertEqual(workers, {"cpu0", "cpu1"})
        self.assertIn("6/6 run", p.stderr)  # the progress line

    def test_resume_skips_complete_and_reruns_failed_and_incomplete(self):
        path = S.small_spider_sweep(self.tmp.name)
        self.assertEqual(self.run_sweep(path).returncode, 0)
        before = record_stamps(self.out)
        p = self.run_sweep(path)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("nothing to run: all 6 variants are complete", p.stderr)
        self.assertEqual(record_stamps(self.out), before)

        names = sorted(before)
        os.remove(os.path.join(self.out, names[1], "result.json"))    # results lost
        rec_path = os.path.join(self.out, names[2], "variant.json")   # a failed run
        rec = S.read_json(rec_path)
        rec["status"], rec["exit_code"] = "failed", 1
        with open(rec_path, "w", encoding="utf-8") as f:
            S.json.dump(rec, f)
        before = record_stamps(self.out)
        p = self.run_sweep(path)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("2 variants to run", p.stderr)
        after = record_stamps(self.out)
        self.assertEqual(sorted(n for n in names if after[n] != before[n]), sorted([names[1], names[2]]))
        for n in names:
            self.check_complete_variant(n)

        # a changed sweep (another value in the base's set) makes every record stale
        path2 = S.small_spider_sweep(self.tmp.name, max_iterations=4)
        p = self.run_sweep(path2)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("6 variants to run", p.stderr)

    def test_failed_variant_is_recorded_with_its_log(self):
        path = S.small_spider_sweep(self.tmp.name, speeds=1, frictions=2,
                                    extra={"parameters": {"friction": {"key": "environment.contact.friction",
                                                                       "values": [0.5, -1]}}})
        p = self.run_sweep(path)
        self.assertEqual(p.returncode, 2, p.stderr)  # checked before running
        self.assertIn("parameters.friction.key: trajopt rejects variant 'friction=-1'", p.stderr)
        p = self.run_sweep(path, "--no-validate")
        self.assertEqual(p.returncode, 3, p.stderr)
        rows = {r["variant"]: r for r in summary.read(os.path.join(self.out, "summary.csv"))}
        self.assertEqual(rows["friction=-1"]["status"], "bad_input")
        self.assertEqual(rows["friction=-1"]["exit_code"], "2")
        self.assertEqual(rows["friction=-1"]["objective"], "")
        with open(os.path.join(self.out, "friction=-1", "trajopt.log"), encoding="utf-8") as f:
            self.assertIn("environment.contact.friction: must be >= 0", f.read())
        self.assertIn(rows["friction=0.5"]["status"], ("converged", "not_converged"))

    def test_ctrl_c_keeps_finished_variants_and_leaves_nothing_half_written(self):
        # slower variants (about 2 s each), so that Ctrl-C comes while some run
        path = S.small_spider_sweep(self.tmp.name, max_iterations=60)
        proc = subprocess.Popen(S.sweep_cmd("run", path, "--trajopt", S.trajopt(), "--workers", "2", "--no-validate"),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and proc.poll() is None:
            if os.path.isdir(self.out) and variant_dirs(self.out):
                break
            time.sleep(0.05)
        self.assertIsNone(proc.poll(), "the sweep ended before it could be interrupted")
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        self.assertEqual(proc.returncode, 130, err)
        self.assertIn("interrupted", err)
        kept = variant_dirs(self.out)
        self.assertTrue(1 <= len(kept) < 6, kept)
        for n in kept:
            self.check_complete_variant(n)
        self.assertEqual(S.temp_files_under(self.out), [])
        rows = summary.read(os.path.join(self.out, "summary.csv"))
        status = {r["variant"]: r["status"] for r in rows}
        self.assertEqual(len(rows), 6)
        # A variant running when Ctrl-C came is "interrupted"; one that finished in the same instant
        # is complete; those never started stay "pending". Which of these occur depends on timing.
        for n, s in status.items():
            if n not in kept:
                self.assertIn(s, ("interrupted", "pending"), (n, s))
        for n, s in status.items():
            self.assertEqual(s in ("converged", "not_converged"), n in kept, (n, s))

        before = record_stamps(self.out)
        p = self.run_sweep(path, "--no-validate")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn(f"{6 - len(kept)} variants to run", p.stderr)
        after = record_stamps(self.out)
        self.assertEqual({n: after[n] for n in kept}, before)
        self.assertEqual(len(after), 6)


if __name__ == "__main__":
    unittest.main()
