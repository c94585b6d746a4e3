#!/usr/bin/env python3
"""Plot a metric of a sweep's summary.csv against one parameter (line plot) or two (heat map).

usage: scripts/plot_sweep.py SUMMARY.csv METRIC --x PARAM [--y PARAM] [--group PARAM]
                             [--out FILE.png] [--title TEXT] [--log-x] [--log-color]

METRIC is any column of summary.csv (objective, iterations, a metric of the sweep file...).
With --x only: one line per value of --group (or of each other parameter combination), the
metric against --x. With --x and --y: a heat map, each cell a variant, its value written in it.
Variants without a result (failed, bad input, interrupted, pending) are marked with a red x
(line plot, at the bottom of the axes) or a hatched red cell (heat map); variants that ran but
did not converge are drawn hollow (line plot) or with their value in brackets (heat map).
Other parameters must be fixed (one value) for a heat map, or give the line plot's groups.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

RESULT = ("converged", "not_converged")


def fail(msg):
    print(f"plot_sweep.py: error: {msg}", file=sys.stderr)
    sys.exit(2)


def read_summary(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if not rows:
        fail(f"{path}: no variants")
    return rows


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def sort_key(text):
    v = number(text)
    return (0, v, "") if v is not None else (1, 0.0, text)


def parameters_of(rows):
    """The parameter columns: those between 'variant' and 'status'."""
    cols = list(rows[0])
    return cols[cols.index("variant") + 1:cols.index("status")]


def check_columns(rows, metric, names):
    cols = list(rows[0])
    if metric not in cols:
        fail(f"no column '{metric}' in the summary; columns: {', '.join(cols)}")
    params = parameters_of(rows)
    for n in names:
        if n and n not in params:
            fail(f"'{n}' is not a parameter of the sweep; parameters: {', '.join(params)}")


def line_plot(ax, rows, metric, x, group, log_x):
    params = parameters_of(rows)
    others = [group] if group else [p for p in params if p != x]
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[p] for p in others), []).append(r)
    failed_x = []
    for key in sorted(groups, key=lambda k: [sort_key(v) for v in k]):
        pts = sorted(groups[key], key=lambda r: sort_key(r[x]))
        xs = [number(r[x]) for r in pts]
        ys = [number(r[metric]) if r["status"] in RESULT else None for r in pts]
        label = ", ".join(f"{p}={v}" for p, v in zip(others, key)) or None
        good = [(a, b) for a, b, r in zip(xs, ys, pts) if b is not None]
        line, = ax.plot([a for a, _ in good], [b for _, b in good], "-", label=label)
        conv = [(a, b) for a, b, r in zip(xs, ys, pts) if b is not None and r["status"] == "converged"]
        nconv = [(a, b) for a, b, r in zip(xs, ys, pts) if b is not None and r["status"] != "converged"]
        ax.plot([a for a, _ in conv], [b for _, b in conv], "o", color=line.get_color())
        ax.plot([a for a, _ in nconv], [b for _, b in nconv], "o", mfc="none", color=line.get_color())
        failed_x += [a for a, b in zip(xs, ys) if b is None]
    if failed_x:
        ax.plot(failed_x, [0.02] * len(failed_x), "x", color="red", ms=9, mew=2, transform=ax.get_xaxis_transform(),
                clip_on=False, label="failed (no result)")
    ax.plot([], [], "o", mfc="none", color="gray", label="not converged")
    ax.set_xlabel(x)
    ax.set_ylabel(metric)
    if log_x:
        ax.set_xscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")


def heat_map(fig, ax, rows, metric, x, y, log_color=False):
    fixed = [p for p in parameters_of(rows) if p not in (x, y) and len({r[p] for r in rows}) > 1]
    if fixed:
        fail(f"a heat map needs every other parameter fixed; {', '.join(fixed)} vary: filter the summary first")
    xs = sorted({r[x] for r in rows}, key=sort_key)
    ys = sorted({r[y] for r in rows}, key=sort_key)
    grid = [[math.nan] * len(xs) for _ in ys]
    cells = {}
    for r in rows:
        i, j = ys.index(r[y]), xs.index(r[x])
        v = number(r[metric]) if r["status"] in RESULT else None
        cells[(i, j)] = (r, v)
        if v is not None:
            grid[i][j] = v
    finite = [v for row in grid for v in row if not math.isnan(v)]
    if log_color and finite and min(finite) <= 0:
        fail(f"--log-color needs positive values; {metric} has {min(finite)}")
    norm = LogNorm() if log_color else None
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    fig.colorbar(im, ax=ax, label=metric)
    if log_color and finite:
        mid = math.sqrt(min(finite) * max(finite))
    else:
        mid = (min(finite) + max(finite)) / 2 if finite else 0
    for (i, j), (r, v) in cells.items():
        if v is None:
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="xx", edgecolor="red", lw=0))
            ax.text(j, i, r["status"].replace("_", " "), ha="center", va="center", color="red", fontsize="small",
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})
        else:
            text = f"{v:.3g}" if r["status"] == "converged" else f"({v:.3g})"
            ax.text(j, i, text, ha="center", va="center", fontsize="small", color="black" if v > mid else "white")
    ax.set_xticks(range(len(xs)), xs)
    ax.set_yticks(range(len(ys)), ys)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title("(value): not converged; red: no result", fontsize="small", loc="right")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("summary", help="a sweep's summary.csv")
    p.add_argument("metric", help="the column to plot")
    p.add_argument("--x", required=True, help="parameter on the x axis")
    p.add_argument("--y", help="second parameter: draws a heat map")
    p.add_argument("--group", help="line plot: one line per value of this parameter")
    p.add_argument("--out", help="PNG file (default: SUMMARY's folder/METRIC_vs_X[_Y].png)")
    p.add_argument("--title", help="plot title (default: the sweep folder's name)")
    p.add_argument("--log-x", action="store_true", help="line plot: logarithmic x axis")
    p.add_argument("--log-color", action="store_true", help="heat map: logarithmic colour scale (positive values)")
    p.add_argument("--dpi", type=int, default=100)
    a = p.parse_args(argv)
    rows = read_summary(a.summary)
    check_columns(rows, a.metric, [a.x, a.y, a.group])
    if a.y and a.group:
        fail("--group is for line plots; a heat map (--y) has no groups")
    if a.y == a.x or a.group == a.x:
        fail(f"--x and --y (or --group) must name two different parameters, got '{a.x}' twice")
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(a.summary)),
                                f"{a.metric}_vs_{a.x}" + (f"_{a.y}" if a.y else "") + ".png")
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    if a.y:
        heat_map(fig, ax, rows, a.metric, a.x, a.y, a.log_color)
    else:
        line_plot(ax, rows, a.metric, a.x, a.group, a.log_x)
    fig.suptitle(a.title or os.path.basename(os.path.dirname(os.path.abspath(a.summary))))
    fig.tight_layout()
    fig.savefig(out, dpi=a.dpi)
    n_bad = sum(r["status"] not in RESULT for r in rows)
    print(f"{out}: {a.metric} of {len(rows)} variants ({n_bad} without a result)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
