"""The output folder's layout and the per-variant record (variant.json) that says whether a
variant's results are complete, which is what resuming relies on.

    OUT/sweep.json            the expanded sweep (variants, metrics): all that gather needs
    OUT/summary.csv           one row per variant
    OUT/<variant>/            result.json, trajectory.csv, trajopt.log, variant.json
    OUT/.work/<variant>/      a variant while it runs; renamed to OUT/<variant>/ when it ends
    OUT/slurm/<submission>/   job script, chunk list and logs of one `sweep submit`

A variant folder appears only once its run has ended (by a rename), so a folder is never
half-written; an interrupted run's work folder is deleted.
"""
import hashlib
import json
import os
import shutil

RECORD = "variant.json"
COMPLETE = ("converged", "not_converged")  # statuses whose results are kept on resume


def sweep_json(out):
    return os.path.join(out, "sweep.json")


def summary_csv(out):
    return os.path.join(out, "summary.csv")


def variant_dir(out, name):
    return os.path.join(out, name)


def work_dir(out, name):
    return os.path.join(out, ".work", name)


def write_json_atomic(path, obj):
    """Write to PATH.tmp.<pid> and rename over PATH: readers see the old or the new file, never a part."""
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def write_text_atomic(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def file_sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def read_record(out, name):
    rec = read_json(os.path.join(variant_dir(out, name), RECORD))
    return rec if isinstance(rec, dict) else None


def matching_record(out, variant, base_sha256):
    """The variant's record if it was made by this variant (same overrides, same base task text)."""
    rec = read_record(out, variant["name"])
    if rec is None or rec.get("overrides") != variant["overrides"] or rec.get("base_sha256") != base_sha256:
        return None
    return rec


def is_complete(out, variant, base_sha256):
    """Complete and valid: its record matches, says converged or not_converged, and its
    result.json reads as a schema-1 result."""
    rec = matching_record(out, variant, base_sha256)
    if rec is None or rec.get("status") not in COMPLETE:
        return False
    result = read_json(os.path.join(variant_dir(out, variant["name"]), "result.json"))
    return isinstance(result, dict) and result.get("schema_version") == 1


def publish(out, name):
    """Move a finished work folder into place, replacing an older folder of the variant."""
    src, dst = work_dir(out, name), variant_dir(out, name)
    if os.path.exists(dst):
        trash = os.path.join(out, ".work", f".old-{name}-{os.getpid()}")
        os.replace(dst, trash)
        os.replace(src, dst)
        shutil.rmtree(trash, ignore_errors=True)
    else:
        os.replace(src, dst)
