"""The sweep file: reading, expansion into variants, and errors that name file, line, column and key."""
import os
import tempfile
import textwrap
import unittest

import sweep_support as S
from sweeplib.expand import expand, set_value_text
from sweeplib.slurm import sbatch_args
from sweeplib.sweep_file import read_sweep
from sweeplib.yaml_marks import SweepError

BASE = os.path.join(S.REPO, "tests", "data", "spider_walk_plain.yaml")


class SweepFileTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def write(self, text, name="s.yaml"):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(textwrap.dedent(text).replace("BASE", BASE))
        return path

    def error_of(self, text):
        path = self.write(text)
        with self.assertRaises(SweepError) as cm:
            read_sweep(path)
        return path, str(cm.exception)

    # --- expansion -------------------------------------------------------------------------
    def test_product_of_lists_and_grids_first_parameter_slowest(self):
        s = read_sweep(self.write("""\
            schema_version: 1
            base: BASE
            set: {horizon.duration: 0.4}
            parameters:
              speed: {key: objectives.1.velocity.0, values: [0.25, 0.5]}
              friction: {key: environment.contact.friction, grid: {start: 0.2, stop: 1.0, num: 5}}
            """))
        vs = expand(s)
        self.assertEqual(len(vs), 10)
        self.assertEqual([v.parameters["speed"] for v in vs], [0.25] * 5 + [0.5] * 5)
        self.assertEqual([v.parameters["friction"] for v in vs[:5]], [0.2, 0.4, 0.6, 0.8, 1.0])
        self.assertEqual(vs[7].name, "speed=0.5_friction=0.6")
        self.assertEqual(vs[7].overrides, ["horizon.duration=0.4", "objectives.1.velocity.0=0.5",
                                           "environment.contact.friction=0.6"])
        self.assertEqual(s.name, "s")  # the file's stem
        self.assertEqual(len({v.name for v in vs}), 10)

    def test_grid_by_step_and_log_grid(self):
        s = read_sweep(self.write("""\
            schema_version: 1
            base: BASE
            parameters:
              w: {key: objectives.0.weight, grid: {start: 1.0e-4, stop: 1.0e-2, num: 3, scale: log}}
              h: {key: [objectives.2.height, robot.initial.root_position.2], grid: {start: 0.07, stop: 0.08, step: 0.005}}
            """))
        w, h = s.parameters
        self.assertEqual(w.values, [1e-4, 1e-3, 1e-2])
        self.assertEqual(h.values, [0.07, 0.075, 0.08])
        v = expand(s)[1]
        self.assertEqual(v.overrides, ["objectives.0.weight=0.0001", "objectives.2.height=0.075",
                                       "robot.initial.root_position.2=0.075"])

    def test_seeded_random_samples_are_reproducible_and_in_range(self):
        text = """\
            schema_version: 1
            base: BASE
            parameters:
              speed: {key: objectives.1.velocity.0, values: [0.25, 0.5]}
              w: {key: objectives.0.weight, random: {low: 1.0e-4, high: 1.0e-2, scale: log}}
              mu: {key: environment.contact.friction, random: {low: 0.3, high: 0.9}}
            samples: 4
            seed: SEED
            """
        a = expand(read_sweep(self.write(text.replace("SEED", "7"), "a.yaml")))
        b = expand(read_sweep(self.write(text.replace("SEED", "7"), "b.yaml")))
        c = expand(read_sweep(self.write(text.replace("SEED", "8"), "c.yaml")))
        self.assertEqual(len(a), 8)
        self.assertEqual([v.parameters for v in a], [v.parameters for v in b])
        self.assertNotEqual([v.parameters for v in a], [v.parameters for v in c])
        for v in a:
            self.assertTrue(1e-4 <= v.parameters["w"] <= 1e-2)
            self.assertTrue(0.3 <= v.parameters["mu"] <= 0.9)
        # the same draws at each grid point, and the --set text reads back to the same double
        self.assertEqual([v.parameters["mu"] for v in a[:4]], [v.parameters["mu"] for v in a[4:]])
        self.assertEqual(len({v.parameters["mu"] for v in a[:4]}), 4)
        mu_text = a[0].overrides[-1].split("=", 1)[1]
        self.assertEqual(float(mu_text), a[0].parameters["mu"])

    def test_values_of_any_type_and_unique_names(self):
        s = read_sweep(self.write("""\
            schema_version: 1
            base: BASE
            parameters:
              v: {key: objectives.1.velocity, values: [[0.5, 0, 0], [0.5, 0.1, 0]]}
              x: {key: objectives.0.weight, values: [1.0000001, 1.0000002]}
            """))
        vs = expand(s)
        self.assertEqual(vs[0].overrides, ["objectives.1.velocity=[0.5, 0, 0]", "objectives.0.weight=1.0000001"])
        self.assertEqual(vs[1].overrides[1], "objectives.0.weight=1.0000002")
        # both weights print as 1 in 6 digits: the names get the index to stay unique
        self.assertEqual(len({v.name for v in vs}), 4)
        self.assertTrue(vs[0].name.startswith("v=0.5+0+0_x=1_v"), vs[0].name)

    def test_no_parameters_is_one_variant(self):
        vs = expand(read_sweep(self.write("schema_version: 1\nbase: BASE\n")))
        self.assertEqual([(v.name, v.overrides) for v in vs], [("base", [])])

    def test_set_value_text_round_trips(self):
        for x in (0.1, 1e-5, 2.0, 1 / 3, -0.25, 12345678.9):
            self.assertEqual(float(set_value_text(x)), x)
        self.assertEqual(set_value_text("a b"), '"a b"')
        self.assertEqual(set_value_text(True), "true")

    def test_spider_sweep_config(self):
        s = read_sweep(S.SPIDER_SWEEP)
        vs = expand(s)
        self.assertEqual(len(vs), 20)
        self.assertEqual(s.base, os.path.join(S.REPO, "configs", "spider_walk.yaml"))
        self.assertEqual([m.name for m in s.metrics], ["distance", "speed_cost", "torque_cost", "final_height"])
        self.assertEqual(s.metrics[0].path, ["frames", -1, "x", 0])

    # --- errors ----------------------------------------------------------------------------
    def assert_error(self, text, where, key, words):
        path, msg = self.error_of(text)
        self.assertTrue(msg.startswith(f"{path}:{where}: {key}: " if key else f"{path}:{where}: "), msg)
        for w in words:
            self.assertIn(w, msg)

    def test_unknown_key_names_line_column_and_allowed(self):
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: environment.contact.friction, valus: [0.5]}
            """, "4:43", "parameters.mu.valus", ["unknown key 'valus'", "allowed keys: key, values, grid, random"])

    def test_missing_base_and_missing_file(self):
        self.assert_error("schema_version: 1\nname: x\n", "1:1", None, ["missing required key 'base'"])
        self.assert_error("schema_version: 1\nbase: nowhere.yaml\n", "2:7", "base", ["does not exist"])

    def test_wrong_types_and_ranges(self):
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: environment.contact.friction, grid: {start: 0.2, stop: "1", num: 3}}
            """, "4:68", "parameters.mu.grid.stop", ["expected a number, got the string '1'"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: environment.contact.friction, grid: {start: 0.2, stop: 1, num: 0}}
            """, "4:76", "parameters.mu.grid.num", ["must be >= 1"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: environment.contact.friction, grid: {start: 0.2, stop: 1, step: -0.1}}
            """, "4:77", "parameters.mu.grid.step", ["does not lead from 0.2 to 1"])
        self.assert_error("schema_version: 2\nbase: BASE\n", "1:17", "schema_version", ["unsupported"])

    def test_values_and_grid_together(self):
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu:
                key: environment.contact.friction
                values: [0.5]
                grid: {start: 0, stop: 1, num: 2}
            """, "5:5", "parameters.mu", ["exactly one of", "got values, grid"])

    def test_duplicate_key_and_bad_yaml(self):
        self.assert_error("schema_version: 1\nbase: BASE\nbase: BASE\n", "3:1", "base", ["duplicate key 'base'"])
        path, msg = self.error_of("schema_version: 1\nbase: [BASE\n")
        self.assertTrue(msg.startswith(f"{path}:3:1: invalid YAML"), msg)

    def test_random_needs_samples_and_samples_needs_random(self):
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: environment.contact.friction, random: {low: 0.2, high: 1}}
            """, "1:1", None, ["missing required key 'samples'"])
        self.assert_error("schema_version: 1\nbase: BASE\nsamples: 3\n", "3:10", "samples", ["there are none"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            samples: 2
            parameters:
              mu: {key: environment.contact.friction, random: {low: 0.0, high: 1, scale: log}}
            """, "5:57", "parameters.mu.random.low", ["needs low > 0"])

    def test_names_and_keys(self):
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              status: {key: environment.contact.friction, values: [1]}
            """, "4:3", "parameters.status", ["summary column name"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters:
              mu: {key: "environment..friction", values: [1]}
            """, "4:13", "parameters.mu.key", ["not a task key path"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            metrics: {d: "frames..x"}
            """, "3:14", "metrics.d", ["not a field path"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters: {mu: {key: environment.contact.friction, values: [1]}}
            metrics: {mu: solver.objective}
            """, "4:11", "metrics.mu", ["already a parameter name"])
        self.assert_error("""\
            schema_version: 1
            base: BASE
            parameters: {mu: {key: environment.contact.friction, values: [1, .nan]}}
            """, "3:66", "parameters.mu.values.1", ["must be finite"])

    def test_local_and_slurm_sections(self):
        s = read_sweep(self.write("""\
            schema_version: 1
            base: BASE
            local: {workers: 3, threads: auto}
            slurm: {partition: short, time: 10, mem: 2G, cpus_per_task: 4, gpus: 1, chunk: 8,
                    extra_args: [--exclusive]}
            """))
        self.assertEqual((s.local.workers, s.local.threads), (3, "auto"))
        self.assertEqual((s.slurm.partition, s.slurm.time, s.slurm.cpus_per_task, s.slurm.gpus, s.slurm.chunk),
                         ("short", "10", 4, 1, 8))
        args = sbatch_args(s, "/o/slurm/x", 3, extra=["--qos=low"])
        for a in ("--array=0-2", "--partition=short", "--time=10", "--mem=2G", "--cpus-per-task=4", "--gres=gpu:1",
                  "--exclusive", "--qos=low", "--output=/o/slurm/x/logs/%A_%a.out"):
            self.assertIn(a, args)
        self.assert_error("schema_version: 1\nbase: BASE\nslurm: {gpu: 1}\n", "3:9", "slurm.gpu", ["unknown key 'gpu'"])
        self.assert_error("schema_version: 1\nbase: BASE\nlocal: {workers: 0}\n", "3:18", "local.workers", ["must be >= 1"])


class ValidateTest(unittest.TestCase):
    """`sweep validate` runs `trajopt validate` on each variant and blames the sweep file's key."""

    def test_trajopt_rejects_a_value(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "bad.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(f"schema_version: 1\nbase: {BASE}\nparameters:\n"
                        "  mu:\n    key: environment.contact.friction\n    values: [0.5, -1]\n")
            p = S.run_sweep("validate", path, "--trajopt", S.trajopt())
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(f"{path}:5:10: parameters.mu.key: trajopt rejects variant 'mu=-1': "
                          "environment.contact.friction: must be >= 0", p.stderr)

    def test_valid_sweep(self):
        p = S.run_sweep("validate", S.SPIDER_SWEEP, "--trajopt", S.trajopt())
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("valid (20 variants)", p.stdout)


if __name__ == "__main__":
    unittest.main()
