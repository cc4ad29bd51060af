# SPDX-License-Identifier: GPL-3.0-or-later
"""Export of the open scene into a hairsr scene folder (docs/blender.md):

  <folder>/<hair name>/scene.json    frames, units, groom, scalp, colliders, head motion, settings
                       groom.hair    the hair at the first frame (rest pose), cyHair, hairsr axes
                       scalp.obj     the scalp patch (when the surface is one)
                       colliders/*.obj   mesh colliders at the first frame (the rest mesh)
                       colliders/NAME/NAME.####.obj  a deforming collider's mesh on every frame
                       guides.abc    the hair's animated positions, when simulated in Blender
                       blender.json  what the import needs: the parent object and, per frame, the
                                     parent-inverse matrix that puts the cache on the moving parent

Geometry is written in world space at the first frame, in hairsr's Y-up axes (formats.py).
Motion (head, moving colliders) is sampled once per frame as rigid transforms relative to the
first frame, written as one key per frame. A mesh collider whose evaluated mesh changes in its
own object space over the range (armature, shape keys, deforming modifiers) is a deforming
collider: its evaluated world-space mesh is written once per frame.
"""

import glob
import json
import os
import re

import bpy
import numpy as np
from mathutils import Matrix

from . import formats, prefs, tools

H2B = np.array(formats.HAIRSR_TO_BLENDER)
B2H = np.array(formats.BLENDER_TO_HAIRSR)


class ExportError(Exception):
    """Something in the Blender scene keeps it from being exported; the message says what."""


class ExportResult:
    def __init__(self):
        self.folder = ""          # absolute scene folder
        self.scene_path = ""      # absolute scene.json
        self.cache_path = ""      # absolute output cache (the scene's "output")
        self.name = ""            # hair object name
        self.parent_name = ""     # object the imported hair is parented to
        self.warnings = []
        self.strands = 0
        self.guides_cache = ""
        self.deforming = []       # names of the colliders exported as per-frame meshes


def existing_export(context, settings=None):
    """The ExportResult of the scene folder already written for the panel's hair object (to
    bake a scene.json edited by hand). Raises ExportError when there is none."""
    s = settings or context.scene.hairsr
    if s.hair_object is None:
        raise ExportError("Choose the hair object")
    res = ExportResult()
    res.name = s.hair_object.name
    res.folder = scene_folder(s, res.name)
    res.scene_path = os.path.join(res.folder, "scene.json")
    side = os.path.join(res.folder, "blender.json")
    if not os.path.isfile(res.scene_path) or not os.path.isfile(side):
        raise ExportError("%s has no exported scene yet: export it first" % res.folder)
    with open(res.scene_path) as f:
        try:
            output = json.load(f).get("output") or "dense.abc"
        except ValueError as e:
            raise ExportError("%s: not valid JSON (%s)" % (res.scene_path, e))
    res.cache_path = os.path.join(res.folder, output)
    with open(side) as f:
        res.parent_name = json.load(f).get("parent_object", "")
    guides = os.path.join(res.folder, "guides.abc")
    res.guides_cache = guides if os.path.isfile(guides) else ""
    return res


def _np_matrix(m):
    return np.array([list(r) for r in m], dtype=np.float64)


def _scale_of(m4):
    return abs(np.linalg.det(m4[:3, :3])) ** (1.0 / 3.0)


def _transform(m4, pts):
    pts = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
    return pts @ m4[:3, :3].T + m4[:3, 3]


def safe_name(name):
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._")
    return s or "object"


def scene_folder(settings, hair_name):
    """Absolute scene folder of a hair object; raises ExportError for an unusable folder."""
    folder = settings.folder or "//hairsr/"
    if folder.startswith("//") and not bpy.data.filepath:
        raise ExportError("Save the .blend first (the folder %s is relative to it), or choose an absolute folder"
                          % folder)
    return os.path.join(os.path.abspath(bpy.path.abspath(folder)), safe_name(hair_name))


def frame_range(scene, settings):
    if settings.use_scene_range:
        return scene.frame_start, scene.frame_end
    if settings.frame_end < settings.frame_start:
        raise ExportError("The frame range ends (%d) before it starts (%d)" % (settings.frame_end, settings.frame_start))
    return settings.frame_start, settings.frame_end


# --- reading Blender data -------------------------------------------------------------------

def hair_kind(ob):
    if ob.type == "CURVES":
        return "CURVES"
    if ob.type == "MESH" and any(p.settings.type == "HAIR" for p in ob.particle_systems):
        return "PARTICLES"
    raise ExportError("%s is neither a hair Curves object nor a mesh with particle hair" % ob.name)


def _particle_system(ob, name):
    systems = [p for p in ob.particle_systems if p.settings.type == "HAIR"]
    if name:
        systems = [p for p in systems if p.name == name]
    if not systems:
        raise ExportError("%s has no hair particle system%s" % (ob.name, " named " + name if name else ""))
    return systems[0]


def read_strands(ob, depsgraph, psys_name=""):
    """The evaluated hair now: (counts [strands] int, world positions [points x 3] float64,
    world radii [points] float64 or None), Blender axes."""
    ev = ob.evaluated_get(depsgraph)
    m = _np_matrix(ev.matrix_world)
    if ob.type == "CURVES":
        d = ev.data
        n, npts = len(d.curves), len(d.points)
        if n == 0:
            raise ExportError("%s holds no curves" % ob.name)
        off = np.empty(n + 1, dtype=np.int32)
        d.curve_offset_data.foreach_get("value", off)
        pos = np.empty(npts * 3, dtype=np.float32)
        d.position_data.foreach_get("vector", pos)
        radius = None
        attr = d.attributes.get("radius")
        if attr is not None and attr.domain == "POINT" and attr.data_type == "FLOAT":
            radius = np.empty(npts, dtype=np.float32)
            attr.data.foreach_get("value", radius)
            radius = radius.astype(np.float64) * _scale_of(m)
        return np.diff(off).astype(np.int64), _transform(m, pos), radius
    # Legacy particle hair. ParticleHairKey.co crashes Blender 3.4 on hair that was never
    # edited; co_object on the evaluated object is safe.
    psys = _particle_system(ev, psys_name)
    mod = next((md for md in ev.modifiers if md.type == "PARTICLE_SYSTEM" and md.particle_system.name == psys.name),
               None)
    if mod is None:
        raise ExportError("%s: no modifier holds particle system %s" % (ob.name, psys.name))
    counts, pts = [], []
    for p in psys.particles:
        keys = p.hair_keys
        counts.append(len(keys))
        for k in keys:
            pts.append(tuple(k.co_object(ev, mod, p)))
    if not counts:
        raise ExportError("%s: particle system %s holds no hair" % (ob.name, psys.name))
    st = psys.settings
    steps = np.concatenate([np.linspace(0.0, 1.0, c) if c > 1 else np.zeros(c) for c in counts])
    root = getattr(st, "root_radius", 1.0)
    tip = getattr(st, "tip_radius", 0.0)
    scale = getattr(st, "radius_scale", 0.01)
    radius = (root + (tip - root) * steps) * scale * _scale_of(m)
    return np.asarray(counts, dtype=np.int64), _transform(m, pts), radius


def mesh_world(ob, depsgraph, local=False):
    """The evaluated mesh now, in world space (object space with `local`), Blender axes:
    (vertices [V x 3], triangles [T x 3])."""
    ev = ob.evaluated_get(depsgraph)
    me = ev.to_mesh()
    try:
        if hasattr(me, "calc_loop_triangles"):
            me.calc_loop_triangles()
        v = np.empty(len(me.vertices) * 3, dtype=np.float32)
        me.vertices.foreach_get("co", v)
        t = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", t)
    finally:
        ev.to_mesh_clear()
    if len(t) == 0:
        raise ExportError("%s has no faces" % ob.name)
    if local:
        return v.reshape(-1, 3).astype(np.float64), t.reshape(-1, 3)
    return _transform(_np_matrix(ev.matrix_world), v), t.reshape(-1, 3)


def head_matrix(context, settings, surface):
    """World matrix of the head source now (4x4 numpy), or None for a still head."""
    src = settings.head_source
    if src == "NONE":
        return None
    if src == "SURFACE":
        ob = surface
    elif src == "OBJECT":
        ob = settings.head_object
        if ob is None:
            raise ExportError("Head motion: choose the head object")
    else:
        arm = settings.head_armature
        if arm is None or arm.pose is None:
            raise ExportError("Head motion: choose the armature")
        pb = arm.pose.bones.get(settings.head_bone)
        if pb is None:
            raise ExportError("Head motion: armature %s has no bone %r" % (arm.name, settings.head_bone))
        return _np_matrix(arm.matrix_world) @ _np_matrix(pb.matrix)
    return _np_matrix(ob.matrix_world)


# --- motion ---------------------------------------------------------------------------------

def motion_keys(relative, frames, pivot):
    """hairsr motion keys from per-frame rigid transforms relative to the first frame (4x4,
    Blender axes) about `pivot` (the moving object's origin at the first frame, Blender world):
    one key per frame, translation and rotation quaternion, in hairsr axes, so that
    x' = R (x - pivot) + pivot + translation. A pivot at the object keeps the translation that
    hairsr interpolates linearly between keys small. Returns (motion dict, largest scale
    deviation)."""
    p = formats.to_hairsr([pivot])[0]
    keys, prev, worst = [], None, 0.0
    for f, d in zip(frames, relative):
        h = B2H @ d @ H2B
        u, s, vt = np.linalg.svd(h[:3, :3])
        worst = max(worst, float(np.max(np.abs(s - 1.0))))
        r = u @ vt
        if np.linalg.det(r) < 0:
            u[:, -1] *= -1
            r = u @ vt
        q = Matrix(r.tolist()).to_quaternion()
        q = np.array([q.w, q.x, q.y, q.z])
        if prev is not None and float(np.dot(prev, q)) < 0:
            q = -q
        prev = q
        t = h[:3, 3] - p + r @ p
        keys.append({"frame": int(f), "translation": [float(x) for x in t],
                     "rotation_quat": [float(x) for x in q]})
    return {"pivot": [float(x) for x in p], "keys": keys}, worst


def _is_identity(ms, tol):
    return all(np.max(np.abs(m - np.eye(4))) <= tol for m in ms)


def _same(a, b, tol):
    return all(np.max(np.abs(x - y)) <= tol for x, y in zip(a, b))


# --- deforming colliders ----------------------------------------------------------------------

def may_deform(ob):
    """Whether the object's evaluated mesh can differ from frame to frame in its own object
    space: it has modifiers (armature, lattice, geometry nodes, ...), shape keys, or animated
    mesh data. Only these are sampled per frame; whether they really deform is measured."""
    if ob.type != "MESH":
        return False
    if len(ob.modifiers) > 0:
        return True
    me = ob.data
    return me.shape_keys is not None or me.animation_data is not None


class DeformTrack:
    """One collider sampled on every frame: its evaluated mesh in object space is compared with
    the first frame's (vertex count, positions within a tolerance); when `write` is set its
    world-space mesh goes to FOLDER/colliders/BASE/BASE.####.obj on every frame (removed again
    at the end when it turns out not to deform)."""

    def __init__(self, ob, base, scene_folder, rest_local, write):
        self.ob = ob
        self.base = base
        self.write = write
        self.rest = rest_local
        size = float(np.linalg.norm(rest_local.max(axis=0) - rest_local.min(axis=0))) if len(rest_local) else 0.0
        self.tol = 1e-5 * size + 1e-9
        self.deforms = False
        self.worst = 0.0
        self.rel_pattern = "colliders/%s/%s.####.obj" % (base, base)
        self.folder = os.path.join(scene_folder, "colliders", base)
        self.written = []
        if write:
            os.makedirs(self.folder, exist_ok=True)
        if os.path.isdir(self.folder):
            self._clear()  # a sequence of an earlier export (maybe longer) is not mixed in
            if not write:
                self.finish(keep=False)

    def _clear(self):
        for old in glob.glob(os.path.join(glob.escape(self.folder), glob.escape(self.base) + ".*.obj")):
            os.remove(old)

    @staticmethod
    def frame_name(base, frame):
        # hairsr's sequenceFramePath: the run of 4 '#' is the frame zero-padded to 4 (-007 below 0).
        return "%s.%04d.obj" % (base, frame)

    def sample(self, depsgraph, frame):
        v, t = mesh_world(self.ob, depsgraph, local=True)
        if v.shape != self.rest.shape:
            self.deforms = True
        else:
            d = float(np.max(np.abs(v - self.rest))) if len(v) else 0.0
            self.worst = max(self.worst, d)
            if d > self.tol:
                self.deforms = True
        if self.write:
            world = _transform(_np_matrix(self.ob.evaluated_get(depsgraph).matrix_world), v)
            path = os.path.join(self.folder, self.frame_name(self.base, frame))
            formats.atomic_write(path, formats.obj_text(formats.to_hairsr(world), t, "%s frame %d" % (self.ob.name, frame)))
            self.written.append(path)

    def finish(self, keep):
        """Keeps the written sequence when `keep`, else removes it (and its empty folder)."""
        if keep:
            return
        for p in self.written:
            if os.path.exists(p):
                os.remove(p)
        self.written = []
        try:
            os.rmdir(self.folder)
        except OSError:
            pass


# --- the export -----------------------------------------------------------------------------

def export_scene(context, settings=None, run_check=False, progress=None):
    """Writes the scene folder for the panel's hair object; returns an ExportResult. Moves the
    scene through its frames and back to the current frame. `progress(done, total)`, when
    given, is called after each frame of the range."""
    from . import playback
    scene = context.scene
    s = settings or scene.hairsr
    hair = s.hair_object
    if hair is None:
        raise ExportError("Choose the hair object (a hair Curves object or a mesh with particle hair)")
    kind = hair_kind(hair)
    start, end = frame_range(scene, s)
    fps = scene.render.fps / scene.render.fps_base
    # Blender stores the unit scale in float32: 0.01 reads back as 0.0099999998.
    mpu = float("%.7g" % (scene.unit_settings.scale_length or 1.0))

    surface = s.surface_object
    if surface is None:
        surface = hair.data.surface if kind == "CURVES" else hair
    if surface is None or surface.type != "MESH":
        raise ExportError("%s has no surface mesh: set the hair's surface, or the panel's Surface" % hair.name)

    res = ExportResult()
    res.name = hair.name
    res.folder = scene_folder(s, hair.name)
    os.makedirs(os.path.join(res.folder, "colliders"), exist_ok=True)
    res.scene_path = os.path.join(res.folder, "scene.json")
    res.cache_path = os.path.join(res.folder, "dense.abc")
    res.parent_name = surface.name

    frame_now, subframe_now = scene.frame_current, scene.frame_subframe
    tracks = []
    wm = context.window_manager
    if progress is None and not bpy.app.background and context.window is not None \
            and hasattr(wm, "progress_begin"):
        # Blender's cursor progress, one step per frame of the range.
        wm.progress_begin(0, max(end - start + 1, 1))
        progress = lambda done, total: wm.progress_update(done)  # noqa: E731
        progress.end = wm.progress_end
    playback.suspend(True)
    try:
        scene.frame_set(start)
        dg = context.evaluated_depsgraph_get()

        # Groom at the rest pose.
        counts, pts, radius = read_strands(hair, dg, s.particle_system)
        keep = counts >= 2
        if not np.all(keep):
            res.warnings.append("%d curve(s) with fewer than 2 points left out" % int(np.sum(~keep)))
            point_keep = np.repeat(keep, counts)
            pts = pts[point_keep]
            radius = radius[point_keep] if radius is not None else None
            counts = counts[keep]
        if len(counts) == 0:
            raise ExportError("%s has no curve of 2 or more points" % hair.name)
        res.strands = int(len(counts))
        widths = (2.0 * radius) if radius is not None else None
        formats.atomic_write(os.path.join(res.folder, "groom.hair"),
                             formats.cyhair_bytes(counts, formats.to_hairsr(pts), widths,
                                                  "Blender %s" % hair.name))

        # Scalp.
        sv, st = mesh_world(surface, dg)
        mode = s.scalp_mode
        if mode == "AUTO":
            mode = "FIND" if formats.is_closed(st) else "PATCH"
        scene_colliders, collider_objects = [], []
        if mode == "PATCH":
            formats.atomic_write(os.path.join(res.folder, "scalp.obj"),
                                 formats.obj_text(formats.to_hairsr(sv), st, surface.name))
        else:
            collider_objects.append((surface, "MESH", "AUTO"))
        for item in s.colliders:
            ob = item.object
            if ob is None or ob == hair or any(ob == o for o, _, _ in collider_objects):
                continue
            collider_objects.append((ob, item.shape, item.attach))

        rest_head = head_matrix(context, s, surface)
        rest_parent = _np_matrix(surface.matrix_world)
        rest_col = [_np_matrix(ob.matrix_world) for ob, _, _ in collider_objects]
        used_names = set()
        for (ob, shape, attach) in collider_objects:
            if ob.type != "MESH":
                raise ExportError("Collider %s is not a mesh" % ob.name)
            base = safe_name(ob.name)
            while base in used_names:
                base += "_"
            used_names.add(base)
            v, t = mesh_world(ob, dg)
            c = {"name": ob.name}
            if shape == "MESH":
                rel = "colliders/%s.obj" % base
                formats.atomic_write(os.path.join(res.folder, rel), formats.obj_text(formats.to_hairsr(v), t, ob.name))
                c.update({"type": "mesh", "mesh": rel})
            elif shape == "SPHERE":
                hv = formats.to_hairsr(v)
                centre = 0.5 * (hv.min(axis=0) + hv.max(axis=0))
                c.update({"type": "sphere", "center": [float(x) for x in centre],
                          "radius": float(np.max(np.linalg.norm(hv - centre, axis=1)))})
            else:
                local = _transform(np.linalg.inv(_np_matrix(ob.matrix_world)), v)
                lo, hi = local.min(axis=0), local.max(axis=0)
                half, centre = 0.5 * (hi - lo), 0.5 * (hi + lo)
                axis = int(np.argmax(half))
                others = [half[i] for i in range(3) if i != axis]
                m = _np_matrix(ob.matrix_world)
                r_local = max(others)
                ends = []
                for sign in (-1.0, 1.0):
                    p = centre.copy()
                    p[axis] += sign * max(half[axis] - r_local, 0.0)
                    ends.append(p)
                a, b = formats.to_hairsr(_transform(m, ends))
                c.update({"type": "capsule", "a": [float(x) for x in a], "b": [float(x) for x in b],
                          "radius": float(r_local * _scale_of(m))})
            c["_attach"] = attach
            # Deforming: sampled per frame when it can deform (or is said to); the per-frame
            # meshes are written when it is to be exported deforming.
            if attach == "DEFORMING" and shape != "MESH":
                raise ExportError("Collider %s: Motion Deforming needs Shape Mesh" % ob.name)
            track = None
            if attach == "DEFORMING" or may_deform(ob):
                write = shape == "MESH" and (attach == "DEFORMING" or (attach == "AUTO" and s.deforming_colliders))
                track = DeformTrack(ob, base, res.folder, mesh_world(ob, dg, local=True)[0], write)
            tracks.append(track)
            scene_colliders.append(c)

        # Per-frame motion (and the hair itself when its guides were simulated in Blender).
        frames = list(range(start, end + 1))
        head_rel, parent_inv, col_rel, guides = [], [], [[] for _ in collider_objects], []
        inv_rest_head = np.linalg.inv(rest_head) if rest_head is not None else None
        for f in frames:
            scene.frame_set(f)
            if any(tr is not None for tr in tracks):
                fdg = context.evaluated_depsgraph_get()
                for tr in tracks:
                    if tr is not None:
                        tr.sample(fdg, f)
            if rest_head is not None:
                head_rel.append(head_matrix(context, s, surface) @ inv_rest_head)
            parent_inv.append(np.linalg.inv(_np_matrix(surface.matrix_world)) @ H2B)
            for i, (ob, _, _) in enumerate(collider_objects):
                col_rel[i].append(_np_matrix(ob.matrix_world) @ np.linalg.inv(rest_col[i]))
            if s.export_guides:
                gc, gp, _ = read_strands(hair, context.evaluated_depsgraph_get(), s.particle_system)
                if len(gc) != len(keep) or not np.array_equal(gc[keep], counts):
                    raise ExportError("%s changes its curves at frame %d: a guide cache needs the same curves on "
                                      "every frame" % (hair.name, f))
                if len(gc) != len(counts):
                    gp = gp[np.repeat(keep, gc)]
                guides.append(formats.to_hairsr(gp).astype(np.float32))
            if progress is not None:
                progress(f - start + 1, len(frames))
    except BaseException:
        for tr in tracks:
            if tr is not None:
                tr.finish(keep=False)
        raise
    finally:
        scene.frame_set(frame_now, subframe=subframe_now)
        playback.suspend(False)
        if progress is not None and hasattr(progress, "end"):
            progress.end()

    extent = float(np.max(np.abs(sv))) + 1.0
    tol = 1e-6 * extent
    out = {"hairsr_scene": 1, "metres_per_unit": float(mpu),
           "frames": {"start": int(start), "end": int(end), "fps": float(fps)}}
    if mode == "PATCH":
        out["scalp"] = {"mesh": "scalp.obj"}
    role = s.groom_role
    if role == "AUTO":
        role = "GUIDES" if kind == "PARTICLES" else "DENSE"
    if s.export_guides:
        if s.groom_role == "DENSE":
            res.warnings.append("guides simulated in Blender: the groom is taken as the guides")
        role = "GUIDES"
        if len(set(counts.tolist())) != 1:
            raise ExportError("Guides simulated in Blender need the same point count on every curve (%s has %d to %d)"
                              % (hair.name, counts.min(), counts.max()))
    samples = 0 if s.export_guides else int(s.samples)
    out["groom"] = {"file": "groom.hair", "format": "hair", "samples": samples}

    if s.export_guides:
        npy = os.path.join(res.folder, "guides_npy")
        formats.write_npy_folder(npy, counts, np.stack(guides), fps, start)
        bake = prefs.bake_executable(context)
        res.guides_cache = os.path.join(res.folder, "guides.abc")
        tools.run_tool([tools.find_hairsr(bake), "import-npy", npy, "-o", res.guides_cache, "--name", "guides",
                        "--progress", "none"])
        out["guides"] = {"cache": "guides.abc"}
    elif s.guide_substeps > 0:
        out["guides"] = {"substeps": int(s.guide_substeps)}

    if head_rel and not _is_identity(head_rel, tol):
        motion, worst = motion_keys(head_rel, frames, rest_head[:3, 3])
        if worst > 1e-4:
            res.warnings.append("the head motion scales (by up to %.3g%%); hairsr takes its rotation and "
                                "translation only" % (100 * worst))
        out["head_motion"] = motion
    else:
        head_rel = [np.eye(4)] * len(frames)
    for c, rel, rest, tr, (ob, shape, _) in zip(scene_colliders, col_rel, rest_col, tracks, collider_objects):
        attach = c.pop("_attach")
        if tr is not None:
            deforming = tr.write and (attach == "DEFORMING" or tr.deforms)
            tr.finish(keep=deforming)
            if deforming:
                c["attach"] = "deforming"
                c["sequence"] = tr.rel_pattern
                res.deforming.append(ob.name)
                continue
            if tr.deforms:
                why = ("its Motion is %s" % attach.capitalize() if attach != "AUTO" else
                       "its Shape is %s" % shape.capitalize() if shape != "MESH" else
                       "Deforming colliders is off")
                res.warnings.append("collider %s deforms (by up to %.3g scene units in its object space), but is "
                                    "exported rigid at frame %d: %s" % (ob.name, tr.worst, start, why))
        if attach == "AUTO":
            if _same(rel, head_rel, tol):
                attach = "HEAD"
            elif _is_identity(rel, tol):
                attach = "STATIC"
            else:
                attach = "OWN"
        c["attach"] = attach.lower()
        if attach == "OWN":
            c["motion"], _ = motion_keys(rel, frames, rest[:3, 3])
    if scene_colliders:
        out["colliders"] = scene_colliders

    model = s.model or (prefs.get(context).default_model if prefs.get(context) else "")
    upres = {"groom_role": role.lower(), "method": s.method, "field": s.field}
    if role == "DENSE":
        upres["guide_ratio"] = float("%.7g" % s.guide_ratio)  # a float32 property
    else:
        upres["dense_count"] = int(s.dense_count)
    if model:
        upres["model"] = os.path.abspath(bpy.path.abspath(model))
    out["upres"] = upres
    out["sim"] = {"substeps": int(s.substeps), "hair_hair": bool(s.hair_hair)}
    out["output"] = "dense.abc"
    formats.atomic_write(res.scene_path, formats.scene_json_text(out))

    sidecar = {"hair_object": hair.name, "parent_object": surface.name, "first_frame": int(start),
               "frames": len(frames),
               "parent_inverse": [float(x) for m in parent_inv for x in m.reshape(-1)],
               "axes": "cache is hairsr Y-up; Blender (x, y, z) = (x, -z, y)"}
    formats.atomic_write(os.path.join(res.folder, "blender.json"), json.dumps(sidecar) + "\n")

    if run_check:
        bake = prefs.bake_executable(context)
        tools.run_tool([tools.find_hairsr(bake), "scene", "check", res.scene_path])
    return res
