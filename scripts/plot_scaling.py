#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Draws how the cost of a bake grows with the dense strand count (docs/benchmarks.md).

    scripts/plot_scaling.py SCALING.csv -o SCALING.png [--title TEXT] [--size WIDTHxHEIGHT]

Needs matplotlib (Debian: apt-get install python3-matplotlib).

CSV layout (one header row, then one row per dense strand count; lines starting with '#' are
comments; columns in any order, other columns ignored):

    strands,bake_ms_per_frame,sim_ms_per_frame[,bake_rss_mb,sim_rss_mb]

    strands            dense strand count (> 0; x, log axis)
    bake_ms_per_frame  hairsr-bake (guides + synthesis + collisions + cache), ms per frame
    sim_ms_per_frame   the full simulation of every dense strand, ms per frame
    bake_rss_mb        optional: peak resident memory of the bake, MB
    sim_rss_mb         optional: peak resident memory of the full simulation, MB

Any cell but `strands` may be empty (not measured, e.g. a full simulation too slow at that
size): that point is left out and the line joins the measured ones. The plot: ms per frame
against strands, log-log, one line per measured column, with the ideal linear growth through
the first point of each as a dashed guide; when memory columns hold values, a second panel
shows peak RSS against strands. Exit status 1 with one line on stderr for a CSV it cannot plot.
"""
import argparse
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in scripts/
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_csv  # noqa: E402

REQUIRED = ("strands", "bake_ms_per_frame", "sim_ms_per_frame")
OPTIONAL = ("bake_rss_mb", "sim_rss_mb")
SERIES = [("bake_ms_per_frame", "hairsr-bake", "#d62728", "o"),
          ("sim_ms_per_frame", "full simulation", "#1f77b4", "s")]
RSS = [("bake_rss_mb", "hairsr-bake", "#d62728", "o"), ("sim_rss_mb", "full simulation", "#1f77b4", "s")]


def load(path):
    header, rows = plot_csv.read_rows(path, REQUIRED, OPTIONAL)
    data = {c: [] for c in REQUIRED + OPTIONAL}
    seen = set()
    for r in rows:
        n = plot_csv.number(path, r, "strands", positive=True)
        if n in seen:
            raise plot_csv.CsvError(f"{path}: data row {r['_line']}: strands {r['strands']} appears twice")
        seen.add(n)
        for c in REQUIRED[1:] + OPTIONAL:
            if c not in header:
                continue
            v = plot_csv.number(path, r, c, allow_empty=True, positive=True)
            if v is not None:
                data[c].append((n, v))
    for c in data:
        data[c].sort()
    if not data["bake_ms_per_frame"] and not data["sim_ms_per_frame"]:
        raise plot_csv.CsvError(f"{path}: no measured ms per frame (columns bake_ms_per_frame, sim_ms_per_frame "
                                "are empty in every row)")
    return data


def finish_log_axes(ax, ylabel, title, xformat, yformat):
    """Log-log axes over the dense strand count, labelled, gridded, with the legend."""
    from matplotlib.ticker import NullFormatter  # matplotlib is imported only once main() found it

    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_major_formatter(xformat)
    ax.yaxis.set_major_formatter(yformat)
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("dense strands (log)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="both", color="#e4e4e4", linewidth=0.6)
    ax.legend(fontsize=9, frameon=False)


def main(argv):
    ap = argparse.ArgumentParser(prog="plot_scaling.py", description="Draws ms/frame against dense strand count.")
    ap.add_argument("csv", help="CSV with strands,bake_ms_per_frame,sim_ms_per_frame[,bake_rss_mb,sim_rss_mb]")
    ap.add_argument("-o", "--output", required=True, help="PNG to write")
    ap.add_argument("--title", default="hairsr: cost per frame against dense strand count")
    ap.add_argument("--size", help="WIDTHxHEIGHT in pixels (default 800x560, 1400x560 with memory columns)")
    a = ap.parse_args(argv)
    prog = "plot_scaling.py"
    try:
        data = load(a.csv)
    except plot_csv.CsvError as e:
        plot_csv.fail(prog, str(e))
    with_rss = bool(data["bake_rss_mb"] or data["sim_rss_mb"])
    try:
        size = plot_csv.parse_size(a.size) if a.size else ((1400 if with_rss else 800), 560)
    except ValueError as e:
        plot_csv.fail(prog, str(e))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        plot_csv.fail(prog, "needs matplotlib (Debian: apt-get install python3-matplotlib)")
    from matplotlib.ticker import FuncFormatter, NullFormatter

    fig = plot_csv.new_figure(size)
    axes = fig.subplots(1, 2 if with_rss else 1, squeeze=False)[0]
    fig.subplots_adjust(left=80.0 / size[0], right=1 - 30.0 / size[0], bottom=70.0 / size[1], top=1 - 70.0 / size[1],
                        wspace=0.25)
    fig.suptitle(a.title, fontsize=13)
    count = FuncFormatter(lambda v, _: f"{v:,.0f}" if v >= 1 else f"{v:g}")
    plain = FuncFormatter(lambda v, _: f"{v:g}")

    ax = axes[0]
    for column, name, colour, marker in SERIES:
        pts = data[column]
        if not pts:
            continue
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ax.plot(xs, ys, color=colour, marker=marker, linewidth=2, markersize=6, label=name, zorder=3)
        if len(pts) > 1:
            ax.plot([xs[0], xs[-1]], [ys[0], ys[0] * xs[-1] / xs[0]], color=colour, linestyle="--", linewidth=1,
                    alpha=0.6, label=f"{name}: linear in strands", zorder=2)
    finish_log_axes(ax, "ms per frame (log)", "time per frame", count, plain)

    if with_rss:
        ax = axes[1]
        for column, name, colour, marker in RSS:
            pts = data[column]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colour, marker=marker, linewidth=2,
                        markersize=6, label=name)
        finish_log_axes(ax, "peak resident memory, MB (log)", "peak memory", count, plain)
    plot_csv.save_png_or_fail(fig, a.output, prog)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
