"""scripts/plot_sweep.py: line plot and heat map from a summary, failed variants marked in red."""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import sweep_support as S

try:
    import matplotlib.image
    HAVE_MPL = True
except ImportError:
    HAVE_MPL = False

COLUMNS = ["variant", "speed", "friction", "status", "exit_code", "iterations", "objective", "constraint_inf",
           "constraint_inf_relative", "solver_status", "solver_seconds", "wall_time", "worker", "attempts", "distance"]


def write_summary(path, failed=()):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for speed in (0.25, 0.5, 0.75):
            for mu in (0.4, 0.8):
                name = f"speed={speed}_friction={mu}"
                if name in failed:
                    w.writerow([name, speed, mu, "failed", 1] + [""] * 10)
                else:
                    status = "converged" if speed < 0.7 else "not_converged"
                    w.writerow([name, speed, mu, status, 0 if status == "converged" else 3, 20, 1.0, 1e-4, 1e-5,
                                status, 1.0, 1.2, "cpu0", 1, 3.5 * speed * mu])


def red_pixels(png):
    img = matplotlib.image.imread(png)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(((r > 0.8) & (g < 0.3) & (b < 0.3)).sum())


@unittest.skipUnless(HAVE_MPL, f"matplotlib is not installed for {sys.executable} (Debian: python3-matplotlib)")
class PlotTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def plot(self, summary_file, *args):
        return subprocess.run([sys.executable, S.PLOT, summary_file, *args], capture_output=True, text=True)

    def test_heat_map_and_line_plot_mark_failed_variants(self):
        good, bad = os.path.join(self.tmp.name, "good.csv"), os.path.join(self.tmp.name, "bad.csv")
        write_summary(good)
        write_summary(bad, failed={"speed=0.5_friction=0.8"})
        for kind in (("--x", "speed", "--y", "friction"), ("--x", "speed", "--group", "friction")):
            pngs = []
            for src in (good, bad):
                png = src.replace(".csv", f"_{kind[2].strip('-')}.png")
                p = self.plot(src, "distance", *kind, "--out", png)
                self.assertEqual(p.returncode, 0, p.stderr)
                self.assertIn("distance of 6 variants", p.stdout)
                pngs.append(png)
            self.assertEqual(red_pixels(pngs[0]), 0, kind)
            self.assertGreater(red_pixels(pngs[1]), 20, kind)

    def test_default_output_name(self):
        src = os.path.join(self.tmp.name, "summary.csv")
        write_summary(src)
        p = self.plot(src, "objective", "--x", "friction")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(os.path.getsize(os.path.join(self.tmp.name, "objective_vs_friction.png")) > 1000)

    def test_errors_name_the_columns(self):
        src = os.path.join(self.tmp.name, "summary.csv")
        write_summary(src)
        p = self.plot(src, "distanc", "--x", "speed")
        self.assertEqual(p.returncode, 2)
        self.assertIn("no column 'distanc'", p.stderr)
        p = self.plot(src, "distance", "--x", "sped")
        self.assertEqual(p.returncode, 2)
        self.assertIn("'sped' is not a parameter of the sweep; parameters: speed, friction", p.stderr)
        p = self.plot(src, "distance", "--x", "speed", "--y", "speed")
        self.assertEqual(p.returncode, 2)
        self.assertIn("two different parameters", p.stderr)

    def test_heat_map_needs_the_other_parameters_fixed(self):
        src = os.path.join(self.tmp.name, "summary.csv")
        write_summary(src)
        p = self.plot(src, "distance", "--x", "speed")  # a line plot groups by friction: fine
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(src, encoding="utf-8") as f:
            text = f.read()
        three = os.path.join(self.tmp.name, "three.csv")
        with open(three, "w", encoding="utf-8") as f:  # a third parameter that varies
            lines = text.splitlines()
            f.write("\n".join([lines[0].replace("friction,", "friction,w,")] +
                              [ln.replace(",0.4,", f",0.4,{i % 2},").replace(",0.8,", f",0.8,{i % 2},")
                               for i, ln in enumerate(lines[1:])]) + "\n")
        p = self.plot(three, "distance", "--x", "speed", "--y", "friction")
        self.assertEqual(p.returncode, 2)
        self.assertIn("w vary", p.stderr)


if __name__ == "__main__":
    unittest.main()
