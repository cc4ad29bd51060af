# SPDX-License-Identifier: GPL-3.0-or-later
"""Files the add-on writes for hairsr, with numpy only (no bpy): cyHair grooms, OBJ meshes,
NumPy guide folders, scene JSON, and the axis change between Blender and hairsr.

Blender scenes are Z-up; hairsr scenes are Y-up (gravity [0, -9.81, 0], previews looking down
-Z), as in Blender's own OBJ export: a Blender point (x, y, z) is (x, z, -y) in hairsr, and a
hairsr point (x, y, z) is (x, -z, y) in Blender (a +90 degree turn about X).
"""

import json
import os
import struct

import numpy as np

# hairsr -> Blender, as a 4x4 matrix acting on column vectors: (x, y, z) -> (x, -z, y).
HAIRSR_TO_BLENDER = ((1.0, 0.0, 0.0, 0.0),
                     (0.0, 0.0, -1.0, 0.0),
                     (0.0, 1.0, 0.0, 0.0),
                     (0.0, 0.0, 0.0, 1.0))
BLENDER_TO_HAIRSR = tuple(tuple(HAIRSR_TO_BLENDER[c][r] for c in range(4)) for r in range(4))


def to_hairsr(points):
    """[N x 3] Blender world coordinates -> [N x 3] float64 hairsr coordinates."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return np.stack((p[:, 0], p[:, 2], -p[:, 1]), axis=1)


def to_blender(points):
    """[N x 3] hairsr coordinates -> [N x 3] float64 Blender coordinates."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return np.stack((p[:, 0], -p[:, 2], p[:, 1]), axis=1)


def atomic_write(path, data):
    """Writes bytes or text to a temporary name beside `path`, then renames it onto `path`."""
    tmp = "%s.tmp-%d" % (path, os.getpid())
    mode = "wb" if isinstance(data, (bytes, bytearray, memoryview)) else "w"
    try:
        with open(tmp, mode) as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def cyhair_bytes(counts, points, widths=None, info="hairsr Blender add-on"):
    """A cyHair .hair file: `counts` [strands] points per strand (2..65536), `points`
    [points x 3] float32 scene units, `widths` [points] float32 diameters or None."""
    counts = np.asarray(counts, dtype=np.int64)
    pts = np.ascontiguousarray(points, dtype="<f4").reshape(-1, 3)
    if len(counts) and (counts.min() < 2 or counts.max() > 65536):
        raise ValueError("cyHair strands need 2 to 65536 points")
    if int(counts.sum()) != len(pts):
        raise ValueError("strand point counts add up to %d, %d points given" % (counts.sum(), len(pts)))
    if not np.all(np.isfinite(pts)):
        raise ValueError("groom positions are not finite")
    flags = 1 | 2  # segments, points
    if widths is not None:
        flags |= 4
    name = info.encode("ascii", "replace")[:87]
    header = struct.pack("<4sIIIIff3f88s", b"HAIR", len(counts), len(pts), flags, 0, 0.0, 0.0,
                         0.0, 0.0, 0.0, name)
    parts = [header, (counts - 1).astype("<u2").tobytes(), pts.tobytes()]
    if widths is not None:
        w = np.ascontiguousarray(widths, dtype="<f4").reshape(-1)
        if len(w) != len(pts):
            raise ValueError("one width per point is needed")
        parts.append(w.tobytes())
    return b"".join(parts)


def obj_text(vertices, triangles, name="mesh"):
    """A Wavefront OBJ of one triangle mesh: `vertices` [V x 3], `triangles` [T x 3] 0-based."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3) + 1
    lines = ["# written by the hairsr Blender add-on", "o " + name]
    lines += ["v %.9g %.9g %.9g" % tuple(r) for r in v]
    lines += ["f %d %d %d" % tuple(r) for r in t]
    return "\n".join(lines) + "\n"


def is_closed(triangles):
    """True when every edge of the triangle mesh is shared by exactly two triangles."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return False
    e = np.concatenate((t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]))
    e.sort(axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def write_npy_folder(folder, counts, positions, fps, first_frame, widths=None):
    """A folder `hairsr import-npy` reads: positions [frames x points x 3] float32,
    curve counts int32, optional widths, meta.json."""
    os.makedirs(folder, exist_ok=True)
    pos = np.ascontiguousarray(positions, dtype="<f4")
    if pos.ndim != 3 or pos.shape[2] != 3:
        raise ValueError("positions must be [frames x points x 3]")
    np.save(os.path.join(folder, "positions.npy"), pos)
    np.save(os.path.join(folder, "curves.npy"), np.asarray(counts, dtype="<i4"))
    wpath = os.path.join(folder, "widths.npy")
    if widths is not None:
        np.save(wpath, np.asarray(widths, dtype="<f4"))
    elif os.path.exists(wpath):
        os.remove(wpath)
    meta = {"format": "hairsr-npy", "version": 1, "fps": float(fps), "first_frame": int(first_frame),
            "frames": int(pos.shape[0]), "curves": int(len(counts)), "points": int(pos.shape[1]),
            "has_widths": widths is not None}
    atomic_write(os.path.join(folder, "meta.json"), json.dumps(meta, indent=2) + "\n")


def scene_json_text(scene):
    return json.dumps(scene, indent=2) + "\n"


def parse_progress_line(line):
    """One line of `--progress json` stderr: the event dict, or None for other lines."""
    line = line.strip()
    if not line.startswith("{"):
        return None
    try:
        event = json.loads(line)
    except ValueError:
        return None
    return event if isinstance(event, dict) and "event" in event else None


def tool_error_line(lines):
    """The tool's one-line error (`hairsr-bake: error: ...`, `hairsr: error: ...`, usage
    errors, cancellation) among stderr lines, or None."""
    for line in reversed(lines):
        s = line.strip()
        if s.startswith(("hairsr-bake: ", "hairsr: ")) and (
                ": error: " in s or "usage error" in s or "internal error" in s or "cancelled" in s):
            return s
    return None
