# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared helpers of the plotting scripts (scripts/plot_bench.py, scripts/plot_scaling.py).

Reading: a CSV with a header row; every problem is a CsvError whose message names the file,
the line and the column, so that a script can print one line and exit with status 1.
Writing: a PNG of exactly the requested pixel size, through a temporary name in the same
folder and a rename, so that a failed run leaves no half-written picture.
"""
import csv
import math
import os
import sys


class CsvError(Exception):
    """A CSV that the script cannot plot (message: FILE:LINE: what is wrong)."""


def read_rows(path, required, optional=()):
    """Reads `path` -> (columns, rows), each row a dict of stripped strings keyed by column.

    `required` columns must be in the header; other columns are kept (the caller ignores the
    ones it does not know). A row with more or fewer cells than the header is refused.
    """
    try:
        with open(path, newline="", encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise CsvError(f"{path}: cannot read: {e.strerror}")
    except UnicodeDecodeError:
        raise CsvError(f"{path}: not a text (UTF-8) CSV file")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise CsvError(f"{path}: empty (expected a header row with {', '.join(required)})")
    reader = csv.reader(lines)
    header = [h.strip() for h in next(reader)]
    missing = [c for c in required if c not in header]
    if missing:
        raise CsvError(f"{path}: line 1: missing column(s) {', '.join(missing)} "
                       f"(header: {','.join(header)}; expected {','.join(list(required) + list(optional))})")
    rows = []
    for i, cells in enumerate(reader, start=2):
        if len(cells) != len(header):
            raise CsvError(f"{path}: data row {i - 1}: {len(cells)} cells, the header has {len(header)}")
        row = {h: c.strip() for h, c in zip(header, cells)}
        row["_line"] = i - 1
        rows.append(row)
    if not rows:
        raise CsvError(f"{path}: no data rows after the header")
    return header, rows


def number(path, row, column, allow_empty=False, positive=False):
    """The cell `column` of `row` as a float; None for an empty cell when `allow_empty`."""
    cell = row.get(column, "")
    if cell == "":
        if allow_empty:
            return None
        raise CsvError(f"{path}: data row {row['_line']}: column {column} is empty")
    try:
        v = float(cell)
    except ValueError:
        raise CsvError(f"{path}: data row {row['_line']}: column {column}: '{cell}' is not a number")
    if not math.isfinite(v):
        raise CsvError(f"{path}: data row {row['_line']}: column {column}: '{cell}' is not finite")
    if positive and v <= 0:
        raise CsvError(f"{path}: data row {row['_line']}: column {column}: {cell} must be > 0 (log axis)")
    return v


def parse_size(text):
    """'1600x600' -> (1600, 600); raises ValueError."""
    try:
        w, h = (int(t) for t in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size '{text}': expected WIDTHxHEIGHT in pixels, e.g. 1600x600")
    if not (200 <= w <= 8000 and 150 <= h <= 8000):
        raise ValueError(f"--size '{text}': width must lie in [200, 8000] and height in [150, 8000] pixels")
    return w, h


def new_figure(size, dpi=100):
    """A matplotlib figure of exactly `size` = (width, height) pixels (Agg, no display)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    w, h = size
    return plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)


def save_png(fig, out, dpi=100):
    """Saves `fig` to `out` (PNG) atomically: a temporary name beside it, then a rename."""
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise CsvError(f"{out}: the folder {folder} does not exist")
    tmp = os.path.join(folder, f".{os.path.basename(out)}.tmp{os.getpid()}.png")
    try:
        fig.savefig(tmp, dpi=dpi, format="png")
        os.replace(tmp, out)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise CsvError(f"{out}: cannot write: {e.strerror}")


def fail(prog, message):
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(1)


def save_png_or_fail(fig, out, prog, dpi=100):
    """save_png(), or the script's one-line error and exit status 1."""
    try:
        save_png(fig, out, dpi)
    except CsvError as e:
        fail(prog, str(e))
