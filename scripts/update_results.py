#!/usr/bin/env python3
"""Regenerates the suite tables of docs/results.md from the current build.

    scripts/update_results.py [--trajopt BIN] [--device cpu|cuda|auto] [--jobs N] [--only NAME] [--no-pictures]
                              [--dry-run] [--gpu-summary FILE]... [--gpu-only] [--results FILE]

docs/results.md marks each generated table with a pair of HTML comments:

    <!-- suite-table NAME: TASK-OR-DIR-OR-GLOB ... -->
    ...the table scripts/run_suite.py writes...
    <!-- /suite-table NAME -->

For every such block (or only NAME) this runs `scripts/run_suite.py TASKS... --markdown` and puts
the fresh table between the markers, with the date and the machine's processor on a line above,
and below it a gallery: per task a strip of five rendered frames (scripts/render_strip.py) and
its gait diagram (`trajopt report --gait-png`), written to docs/images/suite/.
Text outside the markers (the analysis) is left alone: reread it against the new numbers.

--gpu-summary FILE (repeatable) names a summary.json of `scripts/run_suite.py --device cuda` from
a GPU machine (scripts/gpu_benchmarks.sh's step `suite` brings one back as suite_gpu/summary.json);
it is passed on to run_suite.py, whose tables then have a column "GPU s (iterations)" (matched
by task name, "-" for tasks the GPU run lacks) and, above the table, a line naming the card and
the date of its run. With --gpu-only nothing is run: the GPU column and its line of the tables
already in the file are inserted, or replaced, from the summaries; the rest of each block (the
CPU's figures, its "Generated" line, the gallery) stays as it is.
--results FILE works on another copy of docs/results.md.
Exit code 0 when the file was rewritten (whatever the suite's outcome), 2 on bad usage.
"""
import argparse
import datetime
import glob
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_suite  # noqa: E402  (the table's format: its GPU column)

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
RESULTS = os.path.join(REPO, "docs", "results.md")
BLOCK = re.compile(r"(<!-- suite-table (?P<name>[\w-]+): (?P<tasks>[^>]*?) -->\n)(?P<body>.*?)(<!-- /suite-table (?P=name) -->)",
                   re.S)


def pictures(a, tasks, out):
    """Renders a strip and a gait diagram per solved task into docs/images/suite/; returns a table of them."""
    img = os.path.join(REPO, "docs", "images", "suite")
    os.makedirs(img, exist_ok=True)
    rows = ["| task | frames (side view, start to end) | gait (loaded contacts over time) |", "|---|---|---|"]
    for t in tasks:
        name = os.path.splitext(os.path.basename(t))[0]
        result = os.path.join(out, name, "result.json")
        if not os.path.exists(result):
            continue
        strip, gait = os.path.join(img, f"{name}_strip.png"), os.path.join(img, f"{name}_gait.png")
        subprocess.run(["/usr/bin/python3", os.path.join(REPO, "scripts", "render_strip.py"), result, strip, "--trajopt",
                        a.trajopt], check=False)
        subprocess.run([a.trajopt, "-q", "report", result, "--gait-png", gait], check=False, stdout=subprocess.DEVNULL)
        cells = [f"![{name}](images/suite/{os.path.basename(p)})" if os.path.exists(p) else "(not rendered)"
                 for p in (strip, gait)]
        rows.append(f"| {name} | {cells[0]} | {cells[1]} |")
    return "\n".join(rows) + "\n"


def regenerate(a, b, tasks):
    """The block's fresh body: the "Generated" line, run_suite.py's table (with the GPU column where
    --gpu-summary is given) and the gallery; None when the suite wrote no table."""
    with tempfile.TemporaryDirectory() as tmp:
        md = os.path.join(tmp, "table.md")
        cmd = [sys.executable, os.path.join(REPO, "scripts", "run_suite.py"), *tasks, "--trajopt", a.trajopt,
               "--device", a.device, "--jobs", str(a.jobs), "--out", os.path.join(tmp, "out"), "--markdown", md]
        for g in a.gpu_summary:
            cmd += ["--gpu-summary", os.path.abspath(g)]
        subprocess.run(cmd, check=False)
        if not os.path.exists(md):
            return None
        with open(md) as f:
            table = f.read()
        if not a.no_pictures:
            table += "\n" + pictures(a, tasks, os.path.join(tmp, "out"))
    stamp = (f"Generated {datetime.date.today().isoformat()} by scripts/update_results.py "
             f"({a.device}, {os.cpu_count()} cores of {run_suite.processor()}).\n\n")
    return stamp + table


def table_tasks(body):
    """The task names in the first column of the block's suite table."""
    return set(re.findall(r"^\| (\S+) \| (?:yes|no)\b", body, re.M))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trajopt", default=os.path.join(REPO, "build", "apps", "trajopt"))
    ap.add_argument("--device", choices=["cpu", "cuda", "auto"], default="cpu")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--only", help="regenerate this block only")
    ap.add_argument("--no-pictures", action="store_true", help="tables only, no frame strips or gait diagrams")
    ap.add_argument("--dry-run", action="store_true", help="list the blocks and their tasks, run nothing")
    ap.add_argument("--gpu-summary", action="append", default=[], metavar="FILE",
                    help="summary.json of `run_suite.py --device cuda` on a GPU machine: the tables' GPU column "
                         "(repeatable)")
    ap.add_argument("--gpu-only", action="store_true",
                    help="run nothing: insert or replace the GPU column of the tables already there, from --gpu-summary")
    ap.add_argument("--results", default=RESULTS, help="the file to update (default docs/results.md)")
    a = ap.parse_args()
    if a.gpu_only and not a.gpu_summary:
        print("update_results: --gpu-only needs --gpu-summary FILE", file=sys.stderr)
        return 2
    try:
        gpu = run_suite.read_gpu_summaries(a.gpu_summary) if a.gpu_summary else None
    except (OSError, ValueError, KeyError) as e:
        print(f"update_results: --gpu-summary: {e}", file=sys.stderr)
        return 2
    with open(a.results) as f:
        text = f.read()
    blocks = list(BLOCK.finditer(text))
    if not blocks:
        print(f"update_results: no suite-table blocks in {a.results}", file=sys.stderr)
        return 2
    if a.only and a.only not in {b["name"] for b in blocks}:
        print(f"update_results: no block named {a.only}", file=sys.stderr)
        return 2
    tables, matched = {}, set()
    for b in blocks:
        if a.only and b["name"] != a.only:
            continue
        tasks = [p for t in b["tasks"].split() for p in sorted(glob.glob(os.path.join(REPO, t)))]
        print(f"== {b['name']}: {b['tasks']}", flush=True)
        if a.dry_run:
            continue
        if a.gpu_only:
            body = run_suite.merge_gpu_column(b["body"], gpu)
            if body is None:
                print(f"update_results: block {b['name']} holds no suite table yet: left as it is", file=sys.stderr)
                continue
        else:
            body = regenerate(a, b, tasks)
            if body is None:
                print(f"update_results: the suite wrote no table for {b['name']}", file=sys.stderr)
                return 1
        matched |= table_tasks(body)
        tables[b["name"]] = body
    if a.dry_run:
        return 0
    if gpu and gpu["runs"].keys() - matched:
        print(f"update_results: GPU runs with no row in these tables: {', '.join(sorted(gpu['runs'].keys() - matched))}",
              file=sys.stderr)

    def replace(m):
        name = m["name"]
        return m.group(1) + tables[name] + m.group(5) if name in tables else m.group(0)

    with open(a.results, "w") as f:
        f.write(BLOCK.sub(replace, text))
    print(f"rewrote {len(tables)} table(s) in {a.results}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
