# SPDX-License-Identifier: GPL-3.0-or-later
"""Imported caches as hair Curves objects, played back by a frame-change handler.

The Curves object's points hold the cache's float32 positions exactly (hairsr axes, scene
units). The object maps them into Blender: without a parent its matrix is the axis change;
parented to the scalp object, its parent inverse is set per frame to
inverse(parent's world matrix at bake time) x axis change, so the hair lands where it was
simulated and follows later edits of the parent's transform.
"""

import json
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent
from mathutils import Matrix

from . import cache_io, formats, prefs

H2B = Matrix(formats.HAIRSR_TO_BLENDER)

_suspended = False
_readers = {}  # object name -> _Entry
_reported = set()


class _Entry:
    def __init__(self, reader, stamp):
        self.reader = reader
        self.stamp = stamp
        self.buf = np.empty((reader.info.points, 3), dtype=np.float32)


def suspend(flag):
    """Stops the handler while the exporter steps through frames."""
    global _suspended
    _suspended = bool(flag)


def close_all():
    for e in _readers.values():
        e.reader.close()
    _readers.clear()
    _reported.clear()


def _use_h5py(context=None):
    p = prefs.get(context)
    return not (p and p.playback_reader == "NPY")


def _abs(path, ob):
    return os.path.abspath(bpy.path.abspath(path, library=ob.library)) if path else ""


def _reader(ob):
    link = ob.hairsr_cache
    path, npy = _abs(link.filepath, ob), _abs(link.npy_folder, ob)
    use_h5 = _use_h5py()
    marker = path if (use_h5 and cache_io.h5py_available()) else os.path.join(npy, "meta.json")
    try:
        mtime = os.path.getmtime(marker)
    except OSError:
        mtime = None
    stamp = (path, npy, use_h5, mtime)
    e = _readers.get(ob.name_full)
    if e is not None and e.stamp == stamp:
        return e
    if e is not None:
        e.reader.close()
        del _readers[ob.name_full]
    reader = cache_io.open_cache(path, npy, use_h5)
    e = _Entry(reader, stamp)
    _readers[ob.name_full] = e
    return e


def update_object(ob, frame):
    """Shows the cache sample of scene frame `frame` on `ob`. Raises CacheError."""
    e = _reader(ob)
    info = e.reader.info
    if info.points != len(ob.data.points):
        raise cache_io.CacheError("%s holds %d points, the object %s has %d (re-import it)"
                                  % (e.reader.path, info.points, ob.name, len(ob.data.points)))
    e.reader.read(info.sample_of_frame(frame), e.buf)
    ob.data.position_data.foreach_set("vector", e.buf.reshape(-1))
    ob.data.update_tag()
    mats = ob.get("hairsr_parent_inverse")
    if ob.parent is not None and mats is not None and len(mats) >= 16:
        n = len(mats) // 16
        i = min(max(int(round(frame)) - int(ob.get("hairsr_parent_first", info.first_frame)), 0), n - 1)
        m = Matrix([mats[16 * i + 4 * r:16 * i + 4 * r + 4] for r in range(4)])
        if m != ob.matrix_parent_inverse:
            ob.matrix_parent_inverse = m


def update_scene(scene):
    if _suspended:
        return
    for ob in scene.objects:
        if ob.type != "CURVES":
            continue
        link = getattr(ob, "hairsr_cache", None)
        if link is None or not link.enabled:
            continue
        try:
            update_object(ob, scene.frame_current)
            if link.error:
                link.error = ""
        except (cache_io.CacheError, OSError, ValueError, RuntimeError) as err:
            msg = str(err)
            if link.error != msg:
                link.error = msg
            if (ob.name_full, msg) not in _reported:
                _reported.add((ob.name_full, msg))
                print("hairsr: %s: %s" % (ob.name, msg))


@persistent
def on_frame_change(scene, depsgraph=None):
    update_scene(scene)


@persistent
def on_load_post(*args):
    close_all()
    for scene in bpy.data.scenes:
        update_scene(scene)


# --- building objects -----------------------------------------------------------------------

def _build_curves_data(name, counts, positions, context):
    """A new hair Curves datablock with `counts` curves; returns (data, object or None)."""
    counts = [int(c) for c in counts]
    pos = np.ascontiguousarray(positions, dtype=np.float32).reshape(-1, 3)
    data = bpy.data.hair_curves.new(name)
    if hasattr(data, "add_curves"):  # Blender 4.0 and later
        data.add_curves(counts)
        data.position_data.foreach_set("vector", pos.reshape(-1))
        if hasattr(data, "set_types"):
            try:
                data.set_types(type="POLY")
            except (TypeError, RuntimeError):
                pass
        return data, None
    # Blender 3.x: a legacy poly curve, one spline per strand, converted to hair curves
    # (the point order is kept; building through mesh edges would be quadratic).
    bpy.data.hair_curves.remove(data)
    cu = bpy.data.curves.new(name + ".tmp", "CURVE")
    cu.dimensions = "3D"
    co = np.ones((len(pos), 4), dtype=np.float32)
    co[:, :3] = pos
    for c in counts:
        sp = cu.splines.new("POLY")
        sp.points.add(c - 1)
    o = 0
    for sp, c in zip(cu.splines, counts):
        sp.points.foreach_set("co", co[o:o + c].reshape(-1))
        o += c
    ob = bpy.data.objects.new(name, cu)
    context.scene.collection.objects.link(ob)
    view_layer = context.view_layer
    if context.mode != "OBJECT" and context.object is not None:
        bpy.ops.object.mode_set(mode="OBJECT")  # the conversion runs in object mode
    selected = [x for x in view_layer.objects if x.select_get()]
    active = view_layer.objects.active
    for x in selected:
        x.select_set(False)
    ob.select_set(True)
    view_layer.objects.active = ob
    try:
        bpy.ops.object.convert(target="CURVES")
    finally:
        ob.select_set(False)
        for x in selected:
            if x.name in view_layer.objects:
                x.select_set(True)
        view_layer.objects.active = active
    if ob.type != "CURVES":
        raise RuntimeError("converting the strands to hair curves failed")
    if cu.users == 0:
        bpy.data.curves.remove(cu)
    ob.data.name = name
    return ob.data, ob


def hair_material(name, color):
    """A default hair material: Principled Hair BSDF (Cycles, EEVEE) and a matching viewport
    colour (Workbench)."""
    mat = bpy.data.materials.get(name)
    if mat is None:
        mat = bpy.data.materials.new(name)
        mat.use_nodes = True
        nt = mat.node_tree
        nt.nodes.clear()
        out = nt.nodes.new("ShaderNodeOutputMaterial")
        bsdf = nt.nodes.new("ShaderNodeBsdfHairPrincipled")
        if hasattr(bsdf, "parametrization"):
            bsdf.parametrization = "COLOR"
        if "Color" in bsdf.inputs:
            bsdf.inputs["Color"].default_value = color
        bsdf.location = (-300, 0)
        nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
        mat.diffuse_color = color
    return mat


def import_cache(context, cache_path, npy_folder="", name="hairsr hair", parent=None, sidecar=None,
                 role="dense", color=(0.45, 0.25, 0.1, 1.0), fallback_radius=1e-4, replace=True):
    """Creates (or refreshes) the hair Curves object that plays back `cache_path` (or the
    NumPy folder written from it). `sidecar` is the export's blender.json (dict) or None."""
    scene = context.scene
    reader = cache_io.open_cache(cache_path, npy_folder, _use_h5py(context))
    try:
        info = reader.info
        buf = np.empty((info.points, 3), dtype=np.float32)
        reader.read(info.sample_of_frame(scene.frame_current), buf)
    finally:
        reader.close()

    old = bpy.data.objects.get(name) if replace else None
    if old is not None and old.type != "CURVES":
        old = None
    data, made = _build_curves_data(name, info.counts, buf, context)
    if old is not None:
        if made is not None:
            bpy.data.objects.remove(made)
        previous = old.data
        old.data = data
        if previous.users == 0:
            bpy.data.hair_curves.remove(previous)
        ob = old
        _readers.pop(ob.name_full, None)
    elif made is not None:
        ob = made
    else:
        ob = bpy.data.objects.new(name, data)
        scene.collection.objects.link(ob)
    if made is not None and old is None:
        # Move out of the scene's master collection into the parent's collection, if any.
        target = parent.users_collection[0] if parent is not None and parent.users_collection else None
        if target is not None and target != scene.collection:
            target.objects.link(ob)
            scene.collection.objects.unlink(ob)

    radius = data.attributes.get("radius")
    if radius is None:
        radius = data.attributes.new("radius", "FLOAT", "POINT")
    r = (0.5 * info.widths) if info.widths is not None else np.full(info.points, fallback_radius, np.float32)
    radius.data.foreach_set("value", np.ascontiguousarray(r, dtype=np.float32))
    if parent is not None and parent.type == "MESH" and hasattr(data, "surface"):
        data.surface = parent
    data.materials.clear()
    data.materials.append(hair_material("hairsr " + role, color))

    ob.matrix_basis = Matrix.Identity(4)
    for key in ("hairsr_parent_inverse", "hairsr_parent_first"):
        if key in ob:
            del ob[key]
    if parent is not None:
        ob.parent = parent
        if sidecar and sidecar.get("parent_object") == parent.name and sidecar.get("parent_inverse"):
            ob["hairsr_parent_inverse"] = [float(x) for x in sidecar["parent_inverse"]]
            ob["hairsr_parent_first"] = int(sidecar.get("first_frame", info.first_frame))
        else:
            ob.matrix_parent_inverse = parent.matrix_world.inverted() @ H2B
    else:
        ob.parent = None
        ob.matrix_basis = H2B.copy()

    link = ob.hairsr_cache
    rel = bpy.path.relpath if bpy.data.filepath else (lambda p: p)
    link.filepath = rel(os.path.abspath(cache_path)) if cache_path else ""
    link.npy_folder = rel(os.path.abspath(npy_folder)) if npy_folder else ""
    link.role = role
    link.first_frame = info.first_frame
    link.frames = info.frames
    link.points = info.points
    link.error = ""
    link.enabled = True
    _readers.pop(ob.name_full, None)
    update_object(ob, scene.frame_current)
    return ob


def read_sidecar(folder):
    p = os.path.join(folder, "blender.json")
    if not os.path.isfile(p):
        return None
    with open(p) as f:
        return json.load(f)


def register():
    if on_frame_change not in bpy.app.handlers.frame_change_pre:
        bpy.app.handlers.frame_change_pre.append(on_frame_change)
    if on_load_post not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load_post)


def unregister():
    for lst, fn in ((bpy.app.handlers.frame_change_pre, on_frame_change), (bpy.app.handlers.load_post, on_load_post)):
        while fn in lst:
            lst.remove(fn)
    close_all()
