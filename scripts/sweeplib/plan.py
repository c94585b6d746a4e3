"""The plan (OUT/sweep.json): the expanded sweep as the runner, the Slurm array tasks and the
gathering read it, and the check of every variant with `trajopt validate` before anything runs."""
import os
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict

from . import records
from .expand import expand
from .yaml_marks import SweepError

PLAN_VERSION = 1


def make_plan(sweep, trajopt):
    variants = expand(sweep)
    return {
        "plan_version": PLAN_VERSION,
        "name": sweep.name,
        "description": sweep.description,
        "sweep_file": sweep.file,
        "base": sweep.base,
        "base_sha256": records.file_sha256(sweep.base),
        "trajopt": os.path.abspath(trajopt),
        "parameters": [p.name for p in sweep.parameters],
        "metrics": [{"name": m.name, "file": m.file, "path": m.path, "text": m.text} for m in sweep.metrics],
        "variants": [asdict(v) for v in variants],
    }


def load_plan(out):
    plan = records.read_json(records.sweep_json(out))
    if not isinstance(plan, dict) or plan.get("plan_version") != PLAN_VERSION:
        raise SweepError(f"no sweep plan here: {records.sweep_json(out)} is missing or unreadable "
                         "(run `scripts/sweep run` or `scripts/sweep submit` first)")
    return plan


def save_plan(out, plan):
    os.makedirs(out, exist_ok=True)
    old = records.read_json(records.sweep_json(out))
    if isinstance(old, dict) and old.get("name") != plan["name"]:
        raise SweepError(f"{out} holds the sweep '{old.get('name')}', not '{plan['name']}': choose another --out")
    records.write_json_atomic(records.sweep_json(out), plan)


def _source_of(sweep, key):
    """The sweep file key path that sets task key `key` (a parameter, or an entry of `set`)."""
    for p in reversed(sweep.parameters):
        if any(key == k or key.startswith(k + ".") or k.startswith(key + ".") for k in p.keys):
            return p.path + ".key"
    for k, _ in reversed(sweep.fixed):
        if key == k or key.startswith(k + ".") or k.startswith(key + "."):
            return "set." + k
    return None


def validate(sweep, plan, trajopt, jobs=2):
    """`trajopt validate` on each variant; raises SweepError at the sweep file key responsible."""
    def check(v):
        cmd = [trajopt, "-q", "validate", plan["base"]]
        for o in v["overrides"]:
            cmd += ["--set", o]
        p = subprocess.run(cmd, capture_output=True, text=True, check=False)
        return v, p

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for v, p in pool.map(check, plan["variants"]):
            if p.returncode == 0:
                continue
            msg = (p.stderr.strip().splitlines() or [f"exit code {p.returncode}"])[-1]
            msg = re.sub(r"^\[[^\]]*\] \[[a-z]+\] ", "", msg)  # spdlog's time and level
            m = re.match(r"--set: ([^:]+): (.*)$", msg)
            if m:
                src = _source_of(sweep, m.group(1)) or "set"
                raise sweep.doc.error(src, f"trajopt rejects variant '{v['name']}': {m.group(1)}: {m.group(2)}")
            raise sweep.doc.error("base", f"trajopt rejects the base task (variant '{v['name']}'): {msg}")
