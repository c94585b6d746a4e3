"""summary.csv: one row per variant, in sweep order, from sweep.json and the variant folders.

Numbers are written in Python's shortest round-trip form (repr), so a value read back is the
double trajopt wrote into result.json. Lists and mappings are written as JSON."""
import csv
import io
import json
import os

from . import records

# Measured columns: they differ between two runs of the same sweep (compare_summaries skips them).
MEASURED = ("wall_time", "solver_seconds", "worker")

STANDARD = ("status", "exit_code", "iterations", "objective", "constraint_inf", "constraint_inf_relative",
            "solver_status", "solver_seconds", "wall_time", "worker", "attempts")


def lookup(obj, path):
    """The value at a metric path (keys and list indices), or raises KeyError naming the part."""
    for part in path:
        if isinstance(part, int) and isinstance(obj, list):
            if not -len(obj) <= part < len(obj):
                raise KeyError(f"index {part} is out of range (the list has {len(obj)} entries)")
            obj = obj[part]
        elif isinstance(obj, dict) and str(part) in obj:
            obj = obj[str(part)]
        else:
            raise KeyError(f"no '{part}'" + (f" (keys: {', '.join(list(obj)[:20])})" if isinstance(obj, dict) else ""))
    return obj


def cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def header(plan):
    return ["variant"] + plan["parameters"] + list(STANDARD) + [m["name"] for m in plan["metrics"]]


def rows(plan, out, overrides_status=None, warn=None):
    """The summary rows as lists of cells. overrides_status: variant name -> status for variants
    that have no folder (e.g. 'interrupted' for those a Ctrl-C stopped); others are 'pending'."""
    overrides_status = overrides_status or {}
    result_cache = {}
    out_rows = []
    for v in plan["variants"]:
        row = {"variant": v["name"], **{p: v["parameters"][p] for p in plan["parameters"]}}
        rec = records.matching_record(out, v, plan["base_sha256"])
        if rec is None:
            row["status"] = overrides_status.get(v["name"], "pending")
        else:
            row.update(status=rec["status"], exit_code=rec["exit_code"], wall_time=rec["wall_time"],
                       worker=rec["worker"], attempts=len(rec.get("attempts", [])) or 1)
            folder = records.variant_dir(out, v["name"])
            result = records.read_json(os.path.join(folder, "result.json")) if rec["status"] in records.COMPLETE else None
            if isinstance(result, dict):
                s = result.get("solver", {})
                row.update(iterations=s.get("iterations"), objective=s.get("objective"),
                           constraint_inf=s.get("constraint_inf"), constraint_inf_relative=s.get("constraint_inf_relative"),
                           solver_status=s.get("status"), solver_seconds=s.get("seconds"))
                result_cache.clear()
                result_cache["result.json"] = result
                for m in plan["metrics"]:
                    doc = result_cache.get(m["file"])
                    if doc is None:
                        doc = records.read_json(os.path.join(folder, m["file"]))
                        result_cache[m["file"]] = doc
                    if doc is None:
                        if warn:
                            warn(f"{v['name']}: metric '{m['name']}': no readable {m['file']}")
                        continue
                    try:
                        row[m["name"]] = lookup(doc, m["path"])
                    except KeyError as e:
                        if warn:
                            warn(f"{v['name']}: metric '{m['name']}' ({m['text']}): {e.args[0]}")
        out_rows.append([cell(row.get(c)) for c in header(plan)])
    return out_rows


def write(plan, out, overrides_status=None, warn=None):
    """Write OUT/summary.csv atomically; returns the status counts."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    h = header(plan)
    w.writerow(h)
    body = rows(plan, out, overrides_status, warn)
    w.writerows(body)
    records.write_text_atomic(records.summary_csv(out), buf.getvalue())
    counts = {}
    si = h.index("status")
    for r in body:
        counts[r[si]] = counts.get(r[si], 0) + 1
    return counts


def read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def compare(a_rows, b_rows, tol=1e-9, skip=MEASURED):
    """Differences between two summaries (lists of dicts): same variants in the same order and
    the same values, numbers to `tol` (relative to max(1, |a|)); measured columns skipped."""
    problems = []
    if [r["variant"] for r in a_rows] != [r["variant"] for r in b_rows]:
        return [f"the variants differ: {[r['variant'] for r in a_rows]} vs {[r['variant'] for r in b_rows]}"]
    for ra, rb in zip(a_rows, b_rows):
        if set(ra) != set(rb):
            problems.append(f"{ra['variant']}: the columns differ: {sorted(set(ra) ^ set(rb))}")
            continue
        for k in ra:
            if k in skip or ra[k] == rb[k]:
                continue
            try:
                x, y = float(ra[k]), float(rb[k])
            except ValueError:
                problems.append(f"{ra['variant']}: {k}: '{ra[k]}' vs '{rb[k]}'")
                continue
            if abs(x - y) > tol * max(1.0, abs(x)):
                problems.append(f"{ra['variant']}: {k}: {ra[k]} vs {rb[k]} (differ by {abs(x - y):.3g})")
    return problems
