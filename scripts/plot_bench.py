#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Draws the speed/accuracy plot of `hairsr bench` from its CSV (docs/benchmarks.md).

    scripts/plot_bench.py BENCH.csv -o BENCH.png [--title TEXT] [--size WIDTHxHEIGHT]

Needs matplotlib (Debian: apt-get install python3-matplotlib). `hairsr bench --plot X.png`
writes X.csv and runs this script when matplotlib is importable.

CSV layout (one header row, then one row per scene, size, method and variant; lines starting
with '#' are comments; other columns are ignored):

    scene,strands,method,variant,pos_err_mean_mm,pos_err_mean_pct,pos_err_p95_mm,
    len_err_mean,len_err_max,penetration_pct,jitter_ratio,ms_per_frame,peak_rss_mb,bytes_written

    scene             held-out scene name (one row of panels per scene)
    strands           dense strand count (one panel per count)
    method            sim, interp, interp-ftl, follow, paper, paper-tri, delaunay, field, sr, ...
    variant           settings of the row; method sim with variant gt is the ground truth
    pos_err_mean_pct  mean position error against the ground truth, % of strand length (y)
    ms_per_frame      end-to-end wall time per frame in milliseconds (x, log axis, > 0)
    the rest          as the columns of the Markdown table (mm, %, MB, bytes)

The plot: one panel per size (and scene), x = ms per frame (log), y = mean position error in
% of strand length; one colour per method, one marker per variant of a method, one legend;
the ground truth's cost as a dotted vertical line (its error is 0); the Pareto front (no
other point of the panel is both faster and more accurate) as a grey step line with its
points named. Exit status 1 with one line on stderr for a CSV it cannot plot.
"""
import argparse
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in scripts/
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_csv  # noqa: E402

REQUIRED = ("strands", "method", "variant", "pos_err_mean_pct", "ms_per_frame")
OPTIONAL = ("scene", "pos_err_mean_mm", "pos_err_p95_mm", "len_err_mean", "len_err_max", "penetration_pct",
            "jitter_ratio", "peak_rss_mb", "bytes_written")
# Fixed colours so that a method looks the same in every bench picture.
METHOD_ORDER = ["sim", "interp", "interp-ftl", "follow", "paper", "paper-tri", "delaunay", "field", "sr"]
PALETTE = ["#7f7f7f", "#1f77b4", "#17becf", "#8c564b", "#ff7f0e", "#bcbd22", "#9467bd", "#2ca02c", "#d62728",
           "#e377c2", "#393b79", "#637939"]
MARKERS = ["o", "s", "^", "v", "D", "P", "X", "*", "<", ">"]


def load(path):
    _, rows = plot_csv.read_rows(path, REQUIRED, OPTIONAL)
    points = []
    for r in rows:
        strands = plot_csv.number(path, r, "strands", positive=True)
        if strands != int(strands):
            raise plot_csv.CsvError(f"{path}: data row {r['_line']}: column strands: '{r['strands']}' is not a count")
        if not r["method"]:
            raise plot_csv.CsvError(f"{path}: data row {r['_line']}: column method is empty")
        points.append({
            "scene": r.get("scene", ""),
            "strands": int(strands),
            "method": r["method"],
            "variant": r["variant"],
            "ms": plot_csv.number(path, r, "ms_per_frame", positive=True),
            "err": None if r["variant"] == "gt" else plot_csv.number(path, r, "pos_err_mean_pct"),
        })
    return points


def pareto(points):
    """The points no other point beats in both time and error, fastest first."""
    front = []
    for p in sorted(points, key=lambda q: (q["ms"], q["err"])):
        if not front or p["err"] < front[-1]["err"]:
            front.append(p)
    return front


def point_name(p):
    return p["method"] if not p["variant"] else f"{p['method']} ({p['variant']})"


def place_labels(ax, fig, front, others, fontsize):
    """Names the front's points. Each label tries offsets around its point (right, left, above,
    below, then farther out, with a leader line) and takes the first whose box, computed in
    pixels, overlaps no other label and no marker of the panel and stays inside the panel; where
    none is free of markers, the first free of other labels."""
    from matplotlib.transforms import Bbox
    renderer = fig.canvas.get_renderer()
    inside = ax.get_window_extent(renderer)
    markers = []
    for p in others:
        x, y = ax.transData.transform((p["ms"], p["err"]))
        markers.append(Bbox([[x - 6, y - 6], [x + 6, y + 6]]))
    style = dict(fontsize=fontsize, color="#222222", zorder=4,
                 bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
    candidates = []
    for k in range(0, 14):
        step = k * (fontsize + 4)
        for dx in (8, 50):
            candidates += [(dx, 3 + step, "left", "bottom"), (dx, -3 - step, "left", "top"),
                           (-dx, 3 + step, "right", "bottom"), (-dx, -3 - step, "right", "top")]
    labels = []
    for p in front:
        name = point_name(p)
        probe = ax.text(0, 0, name, transform=None, **style)
        ext = probe.get_window_extent(renderer)
        w, h = ext.width + 4, ext.height + 2
        probe.remove()
        px, py = ax.transData.transform((p["ms"], p["err"]))
        chosen = None
        for avoid_markers in (True, False):
            blocked = labels + (markers if avoid_markers else [])
            for dx, dy, ha, va in candidates:
                x0 = px + dx if ha == "left" else px + dx - w
                y0 = py + dy if va == "bottom" else py + dy - h
                box = Bbox([[x0, y0], [x0 + w, y0 + h]])
                if (box.x0 >= inside.x0 and box.x1 <= inside.x1 and box.y0 >= inside.y0 and box.y1 <= inside.y1
                        and not any(box.overlaps(o) for o in blocked)):
                    chosen = (dx, dy, ha, va, box)
                    break
            if chosen is not None:
                break
        if chosen is None:
            chosen = candidates[0] + (None,)
        dx, dy, ha, va, box = chosen
        if box is not None:
            labels.append(box)
        near = abs(dx) < 10 and abs(dy) < fontsize
        ax.annotate(name, (p["ms"], p["err"]), xytext=(dx, dy), textcoords="offset pixels", ha=ha, va=va,
                    arrowprops=None if near else dict(arrowstyle="-", color="#888888", lw=0.6), **style)


def main(argv):
    ap = argparse.ArgumentParser(prog="plot_bench.py", description="Draws hairsr bench's speed/accuracy plot.")
    ap.add_argument("csv", help="the CSV written by hairsr bench --plot")
    ap.add_argument("-o", "--output", required=True, help="PNG to write")
    ap.add_argument("--title", default="hairsr bench: speed / accuracy against the full simulation")
    ap.add_argument("--size", help="WIDTHxHEIGHT in pixels (default: 260 + 440 per size column, "
                                   "120 + 480 per scene row)")
    a = ap.parse_args(argv)
    prog = "plot_bench.py"
    try:
        points = load(a.csv)
    except plot_csv.CsvError as e:
        plot_csv.fail(prog, str(e))
    scenes = list(dict.fromkeys(p["scene"] for p in points))
    sizes = sorted(set(p["strands"] for p in points))
    try:
        size = plot_csv.parse_size(a.size) if a.size else (260 + 440 * len(sizes), 120 + 480 * len(scenes))
    except ValueError as e:
        plot_csv.fail(prog, str(e))
    if not any(p["err"] is not None for p in points):
        plot_csv.fail(prog, f"{a.csv}: only ground-truth rows (variant gt): nothing to compare")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        plot_csv.fail(prog, "needs matplotlib (Debian: apt-get install python3-matplotlib)")

    seen = list(dict.fromkeys(p["method"] for p in points if p["err"] is not None))
    methods = sorted(seen, key=lambda m: (METHOD_ORDER.index(m) if m in METHOD_ORDER else len(METHOD_ORDER), seen.index(m)))
    colour = {}
    for i, m in enumerate(methods):
        colour[m] = PALETTE[METHOD_ORDER.index(m)] if m in METHOD_ORDER else PALETTE[(len(METHOD_ORDER) + i) % len(PALETTE)]
    marker = {}
    for m in methods:
        variants = list(dict.fromkeys(p["variant"] for p in points if p["method"] == m and p["err"] is not None))
        for j, v in enumerate(variants):
            marker[(m, v)] = MARKERS[j % len(MARKERS)]

    fig = plot_csv.new_figure(size)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    legend_w = 230.0 / size[0]
    grid = fig.subplots(len(scenes), len(sizes), sharex=True, sharey=True, squeeze=False)
    fig.subplots_adjust(left=70.0 / size[0], right=1 - legend_w - 20.0 / size[0], bottom=60.0 / size[1],
                        top=1 - 70.0 / size[1], wspace=0.08, hspace=0.25)
    fig.suptitle(a.title, fontsize=13)
    handles = {}
    fronts = []  # (axes, front, points): labelled once the axis ranges are final
    ymax = max(p["err"] for p in points if p["err"] is not None)
    for r, scene in enumerate(scenes):
        for c, n in enumerate(sizes):
            ax = grid[r][c]
            here = [p for p in points if p["scene"] == scene and p["strands"] == n]
            measured = [p for p in here if p["err"] is not None]
            name = f"{n:,} dense strands" + (f", {scene}" if len(scenes) > 1 and scene else "")
            ax.set_title(name, fontsize=11)
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.grid(True, which="major", color="#dddddd", linewidth=0.8)
            ax.grid(True, which="minor", axis="x", color="#eeeeee", linewidth=0.5)
            ax.set_axisbelow(True)
            for g in (p for p in here if p["err"] is None):
                ax.axvline(g["ms"], color="#444444", linestyle=":", linewidth=1.5, zorder=1)
                ax.annotate(f"ground truth\n{g['ms']:.0f} ms", (g["ms"], 1.0), xycoords=("data", "axes fraction"),
                            xytext=(-4, -4), textcoords="offset points", ha="right", va="top", fontsize=8,
                            color="#444444")
            if not measured:
                ax.text(0.5, 0.5, "no measured method", transform=ax.transAxes, ha="center", color="#888888")
                continue
            front = pareto(measured)
            fx = [p["ms"] for p in front]
            fy = [p["err"] for p in front]
            ax.step(fx + [fx[-1] * 1e3], fy + [fy[-1]], where="post", color="#999999", linewidth=6, alpha=0.35,
                    zorder=2, solid_capstyle="round")
            for p in measured:
                h = ax.scatter([p["ms"]], [p["err"]], s=46, color=colour[p["method"]],
                               marker=marker[(p["method"], p["variant"])], edgecolors="black", linewidths=0.5, zorder=3)
                handles.setdefault((p["method"], p["variant"]), h)
            fronts.append((ax, front, measured))
            if r == len(scenes) - 1:
                ax.set_xlabel("ms per frame, end to end (log)")
            if c == 0:
                ax.set_ylabel("mean position error (% of strand length)")
    grid[0][0].set_ylim(0, ymax * 1.12)
    xs = [p["ms"] for p in points]
    grid[0][0].set_xlim(min(xs) / 1.5, max(xs) * 1.5)
    for ax, front, measured in fronts:
        place_labels(ax, fig, front, measured, 8)

    from matplotlib.lines import Line2D
    keys = sorted(handles, key=lambda k: (methods.index(k[0]), list(marker).index(k)))
    entries = [handles[k] for k in keys]
    labels = [point_name({"method": k[0], "variant": k[1]}) for k in keys]
    entries.append(Line2D([], [], color="#999999", linewidth=6, alpha=0.35))
    labels.append("Pareto front (named)")
    entries.append(Line2D([], [], color="#444444", linestyle=":", linewidth=1.5))
    labels.append("ground truth cost")
    fig.legend(entries, labels, loc="upper left", bbox_to_anchor=(1 - legend_w, 1 - 70.0 / size[1]), fontsize=8,
               frameon=False, title="method (variant)", title_fontsize=9, alignment="left")
    plot_csv.save_png_or_fail(fig, a.output, prog)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
