"""Shared helpers of the sweep tests: where things are, a small sweep of the spider walk, and
running scripts/sweep as a user would (through the interpreter that runs the tests).

The trajopt executable comes from $TRAJOPT (ctest passes $<TARGET_FILE:trajopt>), else the
repository's build/apps/trajopt."""
import json
import os
import subprocess
import sys

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.path.join(REPO, "scripts", "sweep")
PLOT = os.path.join(REPO, "scripts", "plot_sweep.py")
SPIDER_SWEEP = os.path.join(REPO, "configs", "sweeps", "spider_speed_friction.yaml")
sys.path.insert(0, os.path.join(REPO, "scripts"))


def trajopt():
    exe = os.environ.get("TRAJOPT") or os.path.join(REPO, "build", "apps", "trajopt")
    if not os.access(exe, os.X_OK):
        raise RuntimeError(f"no trajopt executable at '{exe}': build it, or set TRAJOPT")
    return exe


def small_spider_sweep(folder, output="out", speeds=2, frictions=3, max_iterations=5, name=None, extra=None):
    """configs/sweeps/spider_speed_friction.yaml cut down to speeds x frictions variants of a
    0.4 s horizon and few iterations (about a second each); written to folder/sweep.yaml."""
    with open(SPIDER_SWEEP, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    doc["base"] = os.path.join(REPO, "tests", "data", "spider_walk_plain.yaml")
    if name:
        doc["name"] = name
    doc["set"] = {"horizon.duration": 0.4, "solver.max_iterations": max_iterations}
    doc["parameters"]["speed"]["values"] = doc["parameters"]["speed"]["values"][:speeds]
    doc["parameters"]["friction"]["grid"] = {"start": 0.4, "stop": 0.8, "num": frictions}
    doc["output"] = output
    doc.pop("slurm", None)
    if extra:
        doc.update(extra)
    path = os.path.join(folder, "sweep.yaml")
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    return path


def sweep_cmd(*args):
    return [sys.executable, SWEEP, *args]


def run_sweep(*args, env=None, timeout=600):
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run(sweep_cmd(*args), capture_output=True, text=True, env=full_env, timeout=timeout)


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def temp_files_under(folder):
    """Leftovers of an interrupted write: *.tmp files, and anything under .work/."""
    found = []
    for root, dirs, files in os.walk(folder):
        if os.path.basename(root) == ".work" or ".work" in root.split(os.sep):
            found += [os.path.join(root, x) for x in dirs + files]
        found += [os.path.join(root, f) for f in files if ".tmp" in f]
    return found
