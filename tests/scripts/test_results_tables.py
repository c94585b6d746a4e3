"""scripts/run_suite.py's and scripts/update_results.py's GPU column: a suite run with --device cuda
records the card, --gpu-summary adds the column to run_suite.py's table, and
update_results.py --gpu-only inserts or replaces it in the tables of a copy of docs/results.md
without running anything. Against a fake trajopt (fake_trajopt.py): no build, no GPU needed."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
RUN_SUITE = os.path.join(REPO, "scripts", "run_suite.py")
UPDATE = os.path.join(REPO, "scripts", "update_results.py")
sys.path.insert(0, os.path.join(REPO, "scripts"))
import run_suite  # noqa: E402
from fake_trajopt import CARD  # noqa: E402

DOC = """# Results

Prose before, left alone.

<!-- suite-table walks: {tmp}/alpha.yaml {tmp}/broken.yaml -->
{walks}
| task | frames (side view, start to end) | gait (loaded contacts over time) |
|---|---|---|
| alpha | ![alpha](images/suite/alpha_strip.png) | ![alpha](images/suite/alpha_gait.png) |
<!-- /suite-table walks -->

Prose between, left alone.

<!-- suite-table others: {tmp}/gamma.yaml -->
{others}<!-- /suite-table others -->

Prose after.
"""


def read(path):
    with open(path) as f:
        return f.read()


class ResultsTablesTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.dir = self.tmp.name
        self.trajopt = os.path.join(self.dir, "trajopt")
        with open(self.trajopt, "w") as f:
            f.write(f'#!/bin/sh\nexec "{sys.executable}" "{os.path.join(HERE, "fake_trajopt.py")}" "$@"\n')
        os.chmod(self.trajopt, 0o755)
        for name in ("alpha", "beta", "gamma", "broken"):
            with open(self.task(name), "w") as f:
                f.write(f"name: {name}\nexpect:\n  min_distance: 1.0\n")

    def task(self, name):
        return os.path.join(self.dir, f"{name}.yaml")

    def suite(self, names, device, *extra, out="out"):
        """Runs run_suite.py on the fake; returns (process, summary.json, the --markdown table)."""
        out, md = os.path.join(self.dir, out), os.path.join(self.dir, f"{out}.md")
        p = subprocess.run([sys.executable, RUN_SUITE, *map(self.task, names), "--trajopt", self.trajopt, "--device",
                            device, "--out", out, "--markdown", md, *extra], capture_output=True, text=True)
        summary = os.path.join(out, "summary.json")
        table = read(md) if os.path.exists(md) else None
        return p, summary, table

    def gpu_summary(self, out="gpu"):
        p, summary, _ = self.suite(["alpha", "beta", "broken"], "cuda", "--jobs", "2", out=out)
        self.assertEqual(p.returncode, 1, p.stderr)  # the fake's slip check fails
        return summary

    def update(self, doc, *args):
        return subprocess.run([sys.executable, UPDATE, "--results", doc, *args], capture_output=True, text=True)

    def write_doc(self, walks, others):
        doc = os.path.join(self.dir, "results.md")
        with open(doc, "w") as f:
            f.write(DOC.format(tmp=self.dir, walks=walks, others=others))
        return doc

    def test_gpu_summary_records_card_date_and_failures(self):
        s = json.loads(read(self.gpu_summary()))
        self.assertTrue(s["complete"])
        self.assertEqual(s["jobs"], 2)
        self.assertRegex(s["date"], r"^\d{4}-\d\d-\d\dT")
        runs = {r["task"]: r for r in s["runs"]}
        self.assertEqual((runs["alpha"]["backend"], runs["alpha"]["device"]), ("cuda", CARD))
        self.assertEqual(runs["alpha"]["iterations"], 51)
        self.assertEqual(runs["broken"]["exit_code"], 1)
        self.assertNotIn("device", runs["broken"])

    def test_markdown_gains_the_gpu_column(self):
        summary = self.gpu_summary()
        p, _, table = self.suite(["alpha", "gamma", "broken"], "cpu", "--gpu-summary", summary)
        self.assertEqual(p.returncode, 1, p.stderr)
        lines = table.splitlines()
        self.assertTrue(lines[0].startswith(f"GPU column: {CARD}, run of "), lines[0])
        self.assertIn("2 runs at a time", lines[0])
        self.assertEqual(lines[1], "")
        self.assertIn("| solve [s] | GPU s (iterations) | failed checks, why |", lines[2])
        self.assertEqual(lines[3], "|" + "---|" * 11)
        rows = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[1:-1]] for l in lines[4:]}
        self.assertEqual(rows["alpha"][9], "1.2 (51)")  # 5 / 4 s, 10 x 5 + 1 iterations
        self.assertEqual(rows["alpha"][8], "5.0")  # the CPU's solve [s]
        self.assertEqual(rows["gamma"][9], "-")  # not in the GPU run
        self.assertEqual(rows["broken"][9], "failed (exit 1)")
        self.assertTrue(all(len(r) == 11 for r in rows.values()), rows)

    def test_gpu_only_merges_as_the_suite_would(self):
        summary = self.gpu_summary()
        _, _, walks = self.suite(["alpha", "broken"], "cpu", out="walks")
        _, _, with_gpu = self.suite(["alpha", "broken"], "cpu", "--gpu-summary", summary, out="walks_gpu")
        stamp = "Generated 2026-12-15 by scripts/update_results.py (cpu, 2 cores of a CPU).\n\n"
        doc = self.write_doc(stamp + walks, "")
        before = read(doc)
        p = self.update(doc, "--gpu-only", "--gpu-summary", summary)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("GPU runs with no row in these tables: beta", p.stderr)
        self.assertIn("block others holds no suite table yet", p.stderr)
        after = read(doc)
        self.assertEqual(after, before.replace(walks, with_gpu))  # the rest, gallery included, as it was
        # Again, and from a second summary that replaces alpha's run: one column, one line, new figures.
        self.assertEqual(self.update(doc, "--gpu-only", "--gpu-summary", summary).returncode, 0)
        self.assertEqual(read(doc), after)
        second = os.path.join(self.dir, "second.json")
        s = json.loads(read(summary))
        s["date"] = "2027-01-02T03:04:05"
        s["runs"] = [dict(r, iterations=7, solve_s=0.25) for r in s["runs"] if r["task"] == "alpha"]
        with open(second, "w") as f:
            json.dump(s, f)
        p = self.update(doc, "--gpu-only", "--gpu-summary", summary, "--gpu-summary", second, "--only", "walks")
        self.assertEqual(p.returncode, 0, p.stderr)
        text = read(doc)
        self.assertEqual(text.count("GPU column: "), 1)
        self.assertIn(", 2027-01-02 (", text)
        self.assertIn("| 0.2 (7) | max_slip |", text)
        self.assertEqual(text.count("| GPU s (iterations) |"), 1)
        self.assertIn("Prose between, left alone.\n", text)

    def test_bad_summaries_are_refused(self):
        _, cpu_summary, cpu_table = self.suite(["alpha"], "cpu", out="cpu")
        doc = self.write_doc(cpu_table, "")
        before = read(doc)
        p = self.update(doc, "--gpu-only")
        self.assertEqual(p.returncode, 2)
        self.assertIn("--gpu-only needs --gpu-summary", p.stderr)
        p = self.update(doc, "--gpu-only", "--gpu-summary", cpu_summary)
        self.assertEqual(p.returncode, 2)
        self.assertIn("not a GPU summary", p.stderr)
        p = self.update(doc, "--gpu-only", "--gpu-summary", os.path.join(self.dir, "missing.json"))
        self.assertEqual(p.returncode, 2)
        self.assertEqual(read(doc), before)

    def test_cells_with_pipes_and_empty_cells_are_kept(self):
        gpu = {"runs": {"a": {"iterations": 3, "solve_s": 1.0}}, "line": "GPU column: X."}
        table = ("| task | passed | iterations | failed checks, why |\n|---|---|---|---|\n"
                 "| a | no | | run failed: a | b |\n| c | no | 4 | x |\n")
        merged = run_suite.merge_gpu_column(table, gpu)
        self.assertEqual(merged, "GPU column: X.\n\n| task | passed | iterations | GPU s (iterations) | failed checks, why |\n"
                                 "|---|---|---|---|---|\n| a | no | | 1.0 (3) | run failed: a | b |\n"
                                 "| c | no | 4 | - | x |\n")
        self.assertEqual(run_suite.merge_gpu_column(merged, gpu), merged)
        self.assertIsNone(run_suite.merge_gpu_column("no table here\n", gpu))


if __name__ == "__main__":
    unittest.main()
