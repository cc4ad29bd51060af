# SPDX-License-Identifier: GPL-3.0-or-later
"""Reading hairsr curve caches frame by frame, with numpy only (no bpy).

Two readers with one interface (`info`, `read(sample, out)`, `close()`):
- `H5Cache` reads the Alembic-HDF5 cache itself through h5py (Debian's Blender, whose Python
  is the system Python, imports python3-h5py). The layout (docs/formats.md): the curves
  object's `.prop/.geom` group holds `P.smp0` and `P.smpi/0001...` (float32, rank 1,
  points x 3), `nVertices.smp0`, `width.smp0`, and the `P.info` words that say which samples
  are stored (samples before the first change read as sample 0, after the last change as the
  last one); the time sampling (`<i>.ttpc`, `<i>.time`) is on the root group.
- `NpyCache` reads the folder `hairsr export-npy` writes (positions.npy memory-mapped), for
  Blender builds without h5py (official builds bundle numpy only).
"""

import json
import os

import numpy as np


class CacheError(Exception):
    """A cache or NumPy folder that cannot be read; the message names the file."""


class CacheInfo:
    def __init__(self, frames, first_frame, fps, counts, widths, curves_name):
        self.frames = int(frames)            # samples
        self.first_frame = int(first_frame)  # scene frame of sample 0
        self.fps = float(fps)
        self.counts = np.asarray(counts, dtype=np.int32)  # [curves] points per curve
        self.widths = widths                 # [points] float32 diameters, or None
        self.curves_name = curves_name
        self.points = int(self.counts.sum())

    def sample_of_frame(self, frame):
        """The sample shown at scene frame `frame` (the nearest end outside the cache)."""
        return min(max(int(round(frame)) - self.first_frame, 0), self.frames - 1)


def h5py_available():
    """Whether h5py imports here (tests make it fail to exercise the NumPy fallback)."""
    try:
        import h5py  # noqa: F401
    except ImportError:
        return False
    return True


def _info_words(words):
    """(samples, first changed, last changed, time sampling) from an Alembic `.info`."""
    w = [int(x) for x in np.asarray(words).reshape(-1)]
    w0, rest = w[0], w[1:]
    ts = 0
    if w0 & 0x40:
        if not rest:
            raise CacheError("bad .info attribute")
        ts, rest = rest[-1], rest[:-1]
    if len(rest) == 0:
        n, first, last = 1, 0, 0
    elif len(rest) == 1:
        n = rest[0]
        first, last = (1, n - 1) if (w0 & 0x80) and n > 1 else (0, 0)
    elif len(rest) == 3:
        n, first, last = rest
    else:
        raise CacheError("bad .info attribute")
    return n, first, last, ts


class H5Cache:
    def __init__(self, path):
        import h5py
        self.path = path
        try:
            self._f = h5py.File(path, "r")
        except OSError as e:
            raise CacheError("%s: cannot open the cache (%s)" % (path, e))
        try:
            self._geom, name = self._find_curves()
            g = self._geom
            n, self._first, self._last, ts = _info_words(g.attrs["P.info"])
            counts = g["nVertices.smp0"][()]
            widths = g["width.smp0"][()].astype(np.float32) if "width.smp0" in g else None
            root = self._f["/"].attrs
            if ts > 0 and ("%d.ttpc" % ts) in root:
                spf = float(np.asarray(root["%d.ttpc" % ts]).reshape(-1)[0])
                start = float(np.asarray(root["%d.time" % ts]).reshape(-1)[0])
            else:
                spf, start = 1.0, 0.0
            fps = 1.0 / spf
            self.info = CacheInfo(n, round(start * fps), fps, counts, widths, name)
        except (KeyError, ValueError, CacheError) as e:
            self._f.close()
            raise CacheError("%s: not a hairsr curve cache (%s)" % (path, e))
        if widths is not None and len(widths) != self.info.points:
            self.info.widths = None
        self._smpi = self._geom["P.smpi"] if "P.smpi" in self._geom else None

    def _find_curves(self):
        """The `.geom` group of the first curves object under /ABC (depth first)."""
        stack = [self._f["ABC"]]
        while stack:
            g = stack.pop(0)
            for key in g:
                if key == ".prop":
                    continue
                child = g[key]
                if not hasattr(child, "keys"):
                    continue
                prop = child.get(".prop")
                if prop is not None and ".geom" in prop and "P.info" in prop[".geom"].attrs:
                    return prop[".geom"], key
                stack.append(child)
        raise CacheError("no curves object under /ABC")

    def read(self, sample, out):
        """Positions of `sample` into `out`, a C-contiguous float32 array of points x 3."""
        if not 0 <= sample < self.info.frames:
            raise CacheError("%s: sample %d is outside 0-%d" % (self.path, sample, self.info.frames - 1))
        i = sample
        if i > self._last:
            i = self._last
        if i < self._first:
            i = 0
        ds = self._geom["P.smp0"] if i == 0 else self._smpi["%04d" % i]
        if ds.shape[0] != out.size:
            raise CacheError("%s: sample %d holds %d floats, expected %d" % (self.path, sample, ds.shape[0], out.size))
        ds.read_direct(out.reshape(-1))

    def close(self):
        try:
            self._f.close()
        except Exception:
            pass


class NpyCache:
    def __init__(self, folder):
        self.path = folder
        meta_path = os.path.join(folder, "meta.json")
        try:
            with open(meta_path) as f:
                meta = json.load(f)
            counts = np.load(os.path.join(folder, "curves.npy"))
            self._pos = np.load(os.path.join(folder, "positions.npy"), mmap_mode="r")
            wpath = os.path.join(folder, "widths.npy")
            widths = np.load(wpath).astype(np.float32) if meta.get("has_widths") and os.path.exists(wpath) else None
        except (OSError, ValueError) as e:
            raise CacheError("%s: cannot read the NumPy cache folder (%s)" % (folder, e))
        if meta.get("format") != "hairsr-npy":
            raise CacheError("%s: not written by hairsr export-npy" % meta_path)
        pts = int(np.asarray(counts).sum())
        if self._pos.dtype != np.float32 or self._pos.ndim != 3 or self._pos.shape[1:] != (pts, 3) \
                or self._pos.shape[0] != int(meta.get("frames", -1)):
            raise CacheError("%s: positions.npy does not match meta.json and curves.npy" % folder)
        self.info = CacheInfo(self._pos.shape[0], meta.get("first_frame", 1), meta.get("fps", 24.0),
                              counts, widths, meta.get("curves_name", ""))

    def read(self, sample, out):
        if not 0 <= sample < self.info.frames:
            raise CacheError("%s: sample %d is outside 0-%d" % (self.path, sample, self.info.frames - 1))
        np.copyto(out.reshape(-1, 3), self._pos[sample])

    def close(self):
        self._pos = None


def open_cache(cache_path, npy_folder="", use_h5py=True):
    """The reader for a cache: h5py on the .abc where allowed and importable, else the
    NumPy folder (which must exist)."""
    if use_h5py and cache_path and h5py_available():
        return H5Cache(cache_path)
    if npy_folder and os.path.isfile(os.path.join(npy_folder, "meta.json")):
        return NpyCache(npy_folder)
    raise CacheError("%s: h5py does not import here and there is no NumPy export of it (%s)"
                     % (cache_path, npy_folder or "none"))
