#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Draws training loss curves from `hairsr train` loss logs (docs/model.md).

    scripts/plot_loss.py LOG.loss.csv [LOG2.loss.csv ...] -o LOSS.png [--baseline-mm MM]
                         [--title TEXT] [--size WIDTHxHEIGHT]

Needs matplotlib (Debian: apt-get install python3-matplotlib). `hairsr train --plot X.png`
runs it on the run's loss log and every `--plot-also` log when matplotlib is importable.

CSV layout (the loss log `hairsr train` writes beside the model, MODEL.loss.csv; one header
row, lines starting with '#' are comments; other columns are ignored):

    step,train_loss,learning_rate,val_rms[,kept]

    step           training step (0: the validation of the initial weights)
    train_loss     training loss of the step in normalised units; empty on validation-only rows
    learning_rate  the step's learning rate (not drawn)
    val_rms        validation RMS position error in metres (radians for a rotation field) at
                   the steps where validation ran; empty elsewhere
    kept           optional: 1 where the model kept so far was saved (not drawn)

The plot: two panels sharing the step axis, one colour per log (the legend is the file name
without .loss.csv, .csv and .hsrm). Top: training loss per step (log axis), pale = raw, dark
= centred moving mean over about a 40th of the steps. Bottom: validation RMS in mm (log axis)
with markers; `--baseline-mm` adds the bilinear baseline as a grey line. Exit status 1 with
one line on stderr for a log it cannot plot.
"""
import argparse
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in scripts/
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_csv  # noqa: E402

REQUIRED = ("step", "train_loss", "val_rms")
OPTIONAL = ("learning_rate", "kept")
PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]


def run_name(path):
    name = os.path.basename(path)
    for suffix in (".loss.csv", ".csv", ".hsrm"):
        if name.endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
    return name


def load(path):
    _, rows = plot_csv.read_rows(path, REQUIRED, OPTIONAL)
    log = {"name": run_name(path), "step": [], "train": [], "val_step": [], "val": []}
    for r in rows:
        step = plot_csv.number(path, r, "step")
        train = plot_csv.number(path, r, "train_loss", allow_empty=True)
        val = plot_csv.number(path, r, "val_rms", allow_empty=True)
        if train is not None:
            log["step"].append(step)
            log["train"].append(train)
        if val is not None:
            log["val_step"].append(step)
            log["val"].append(val * 1e3)
    if not log["step"]:
        raise plot_csv.CsvError(f"{path}: no training steps (column train_loss is empty in every row)")
    return log


def moving_mean(ys, window):
    half = window // 2
    out = []
    for i in range(len(ys)):
        part = [y for y in ys[max(0, i - half): i + half + 1] if math.isfinite(y)]
        out.append(sum(part) / len(part) if part else float("nan"))
    return out


def pale(colour):
    r, g, b = (int(colour[i: i + 2], 16) for i in (1, 3, 5))
    return "#%02x%02x%02x" % tuple(255 - (255 - c) // 4 for c in (r, g, b))


def main(argv):
    ap = argparse.ArgumentParser(prog="plot_loss.py", description="Draws hairsr train loss curves.")
    ap.add_argument("csv", nargs="+", help="loss logs (MODEL.loss.csv)")
    ap.add_argument("-o", "--output", required=True, help="PNG to write")
    ap.add_argument("--baseline-mm", type=float, default=0.0, help="bilinear validation RMS, mm (0: none)")
    ap.add_argument("--title", default="")
    ap.add_argument("--size", default="900x840", help="WIDTHxHEIGHT in pixels (default 900x840)")
    a = ap.parse_args(argv)
    prog = "plot_loss.py"
    try:
        logs = [load(p) for p in a.csv]
    except plot_csv.CsvError as e:
        plot_csv.fail(prog, str(e))
    if not (a.baseline_mm >= 0 and math.isfinite(a.baseline_mm)):
        plot_csv.fail(prog, f"--baseline-mm {a.baseline_mm}: must be a finite number >= 0")
    try:
        size = plot_csv.parse_size(a.size)
    except ValueError as e:
        plot_csv.fail(prog, str(e))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        plot_csv.fail(prog, "needs matplotlib (Debian: apt-get install python3-matplotlib)")

    fig = plot_csv.new_figure(size)
    top, bottom = fig.subplots(2, 1, sharex=True)
    fig.subplots_adjust(left=90.0 / size[0], right=1 - 25.0 / size[0], bottom=60.0 / size[1],
                        top=1 - (70.0 if a.title else 40.0) / size[1], hspace=0.18)
    if a.title:
        fig.suptitle(a.title, fontsize=13)
    max_step = max(max(l["step"]) for l in logs)
    for k, log in enumerate(logs):
        colour = PALETTE[k % len(PALETTE)]
        window = max(1, len(log["step"]) // 40) | 1
        ok = [(s, y) for s, y in zip(log["step"], log["train"]) if y > 0]
        if ok:
            top.plot([s for s, _ in ok], [y for _, y in ok], color=pale(colour), linewidth=1)
        mean = moving_mean(log["train"], window)
        okm = [(s, y) for s, y in zip(log["step"], mean) if y > 0]
        if okm:
            top.plot([s for s, _ in okm], [y for _, y in okm], color=colour, linewidth=2,
                     label=f"{log['name']} ({window}-step mean)")
        okv = [(s, y) for s, y in zip(log["val_step"], log["val"]) if y > 0]
        if okv:
            bottom.plot([s for s, _ in okv], [y for _, y in okv], color=colour, linewidth=2, marker="o",
                        markersize=4, label=log["name"])
    if a.baseline_mm > 0:
        bottom.axhline(a.baseline_mm, color="#6e6e6e", linewidth=1.5, label=f"bilinear baseline ({a.baseline_mm:g} mm)")
    from matplotlib.ticker import FuncFormatter
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for ax in (top, bottom):
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(plain)
        ax.grid(True, which="both", color="#e4e4e4", linewidth=0.6)
        ax.set_xlim(0, max_step)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=9, frameon=False)
    top.set_title("training loss", fontsize=11)
    top.set_ylabel("loss (normalised units, log)")
    bottom.set_title("validation RMS", fontsize=11)
    bottom.set_ylabel("RMS position error, mm (log)")
    bottom.set_xlabel("step")
    plot_csv.save_png_or_fail(fig, a.output, prog)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
