# SPDX-License-Identifier: GPL-3.0-or-later
"""A small animated character for the hairsr Blender add-on: a head that turns and nods, a
scalp patch on it, shoulders that shrug, and a groom of hair Curves growing from the scalp
down to the shoulders. Used by demo.py and by the add-on's tests (tests/plugin/blender).

Blender axes (Z up, the character faces -Y), metres.
"""

import math

import bmesh
import bpy
import numpy as np

HEAD_CENTRE = (0.0, 0.0, 1.60)
HEAD_RADIUS = 0.10


def _mesh_object(name, bm, collection):
    me = bpy.data.meshes.new(name)
    bm.to_mesh(me)
    bm.free()
    ob = bpy.data.objects.new(name, me)
    collection.objects.link(ob)
    return ob


def _uv_sphere(radius, u=24, v=12):
    bm = bmesh.new()
    try:
        bmesh.ops.create_uvsphere(bm, u_segments=u, v_segments=v, radius=radius)
    except TypeError:  # Blender before 3.0 named it diameter
        bmesh.ops.create_uvsphere(bm, u_segments=u, v_segments=v, diameter=radius)
    return bm


def _material(name, color):
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = color
    return mat


def groom_strands(strands, points, length, seed=3):
    """Roots on the scalp cap (within 65 degrees of the top, the face left free); each strand
    leaves along the normal, hugs the head combed backwards and falls below it, kept outside
    the head. Returns [strands x points x 3] head-local metres."""
    rng = np.random.default_rng(seed)
    out = np.empty((strands, points, 3))
    # Fibonacci points on the cap give an even cover; the face (-Y) keeps a forehead.
    cand = int(strands * 1.5) + 8
    i = np.arange(cand) + 0.5
    cos_max = math.cos(math.radians(65))
    z = 1.0 - i / cand * (1.0 - cos_max)
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    n = np.stack((np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z), axis=1)
    n = n[~((n[:, 1] < -0.2) & (n[:, 2] < 0.8))][:strands]
    if len(n) < strands:
        raise ValueError("too few roots on the cap")
    step = length / (points - 1)
    fall = np.array((0.0, 0.3, -1.0))  # down, combed slightly backwards (+Y)
    for s in range(strands):
        pos = n[s] * HEAD_RADIUS * 1.005
        d = n[s]
        jitter = rng.normal(0.0, 0.08, 3)
        for k in range(points):
            out[s, k] = pos
            radial = pos / np.linalg.norm(pos)
            tangent = fall + jitter - np.dot(fall + jitter, radial) * radial
            if np.linalg.norm(tangent) < 1e-6:
                tangent = fall
            d = 0.4 * d + tangent / np.linalg.norm(tangent)
            d /= np.linalg.norm(d)
            pos = pos + d * step
            r = np.linalg.norm(pos)
            if r < HEAD_RADIUS * 1.03:
                pos = pos / r * HEAD_RADIUS * 1.03
    return out


def add_curves(name, strands_xyz, surface, radius, collection):
    """A hair Curves object holding [strands x points x 3] object-local points."""
    strands, points, _ = strands_xyz.shape
    pos = np.ascontiguousarray(strands_xyz, dtype=np.float32).reshape(-1, 3)
    data = bpy.data.hair_curves.new(name)
    if hasattr(data, "add_curves"):  # Blender 4.0+
        data.add_curves([points] * strands)
        data.position_data.foreach_set("vector", pos.ravel())
        ob = bpy.data.objects.new(name, data)
        collection.objects.link(ob)
    else:  # Blender 3.x: a poly curve converted to hair curves
        bpy.data.hair_curves.remove(data)
        cu = bpy.data.curves.new(name, "CURVE")
        cu.dimensions = "3D"
        co = np.ones((strands, points, 4), dtype=np.float32)
        co[..., :3] = strands_xyz
        for s in range(strands):
            sp = cu.splines.new("POLY")
            sp.points.add(points - 1)
            sp.points.foreach_set("co", co[s].ravel())
        ob = bpy.data.objects.new(name, cu)
        collection.objects.link(ob)
        vl = bpy.context.view_layer
        for o in vl.objects:
            o.select_set(False)
        ob.select_set(True)
        vl.objects.active = ob
        bpy.ops.object.convert(target="CURVES")
        if cu.users == 0:
            bpy.data.curves.remove(cu)
        ob.data.name = name
    attr = ob.data.attributes.get("radius") or ob.data.attributes.new("radius", "FLOAT", "POINT")
    attr.data.foreach_set("value", np.full(strands * points, radius, dtype=np.float32))
    if hasattr(ob.data, "surface"):
        ob.data.surface = surface
    return ob


def rig_shoulders(shoulders, frames, shrug, collection):
    """Deforms the shoulders with an armature instead of moving them: three upright bones
    (chest in the middle, one per shoulder 12 cm out); the vertices are weighted from the
    chest to the shoulder bones by |x| (smoothstep over 15 cm). The shoulder bones rise by
    `shrug`, the chest by 40% of it, over the range and back (a shrug that bends the mesh).
    Returns the armature object."""
    arm = bpy.data.objects.new("ShoulderRig", bpy.data.armatures.new("ShoulderRig"))
    collection.objects.link(arm)
    arm.location = shoulders.location
    vl = bpy.context.view_layer
    vl.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    for name, x in (("chest", 0.0), ("shoulder.L", 0.12), ("shoulder.R", -0.12)):
        b = arm.data.edit_bones.new(name)
        b.head, b.tail = (x, 0.0, -0.05), (x, 0.0, 0.05)  # upright: the bone's Y axis is world Z
    bpy.ops.object.mode_set(mode="OBJECT")
    co = np.empty(len(shoulders.data.vertices) * 3, dtype=np.float64)
    shoulders.data.vertices.foreach_get("co", co)
    x = co.reshape(-1, 3)[:, 0]
    s = np.clip(np.abs(x) / 0.15, 0.0, 1.0)
    side = s * s * (3.0 - 2.0 * s)
    groups = {n: shoulders.vertex_groups.new(name=n) for n in ("chest", "shoulder.L", "shoulder.R")}
    for i in range(len(x)):
        groups["chest"].add([i], float(1.0 - side[i]), "REPLACE")
        if side[i] > 0.0:
            groups["shoulder.L" if x[i] > 0 else "shoulder.R"].add([i], float(side[i]), "REPLACE")
    mod = shoulders.modifiers.new("ShoulderRig", "ARMATURE")
    mod.object = arm
    shoulders.parent = arm
    shoulders.location = (0.0, 0.0, 0.0)
    for f in range(1, frames + 1):
        t = (f - 1) / max(frames - 1, 1)
        rise = shrug * math.sin(math.pi * t)
        for name, k in (("chest", 0.4), ("shoulder.L", 1.0), ("shoulder.R", 1.0)):
            pb = arm.pose.bones[name]
            pb.location = (0.0, k * rise, 0.0)
            pb.keyframe_insert("location", frame=f)
    return arm


def build_character(frames=24, strands=400, points=12, hair_length=0.34, turn_deg=35.0, nod_deg=12.0,
                    shrug=0.04, fps=24, shoulder_rig=False):
    """Builds the character in the current scene, animated over frames 1..frames. Returns a
    dict of its objects: head, scalp, hair, shoulders (and rig with `shoulder_rig`: then the
    shoulders do not move but deform, raised by an armature; see rig_shoulders)."""
    scene = bpy.context.scene
    for ob in list(scene.objects):
        bpy.data.objects.remove(ob)
    scene.frame_start, scene.frame_end = 1, frames
    scene.render.fps, scene.render.fps_base = fps, 1.0
    scene.frame_set(1)
    col = scene.collection

    head = _mesh_object("Head", _uv_sphere(HEAD_RADIUS * 0.98, 32, 16), col)
    head.location = HEAD_CENTRE
    head.data.materials.append(_material("skin", (0.8, 0.62, 0.5, 1.0)))

    bm = _uv_sphere(HEAD_RADIUS, 32, 16)
    cut = HEAD_RADIUS * math.cos(math.radians(72))
    bmesh.ops.delete(bm, geom=[v for v in bm.verts if v.co.z < cut], context="VERTS")
    scalp = _mesh_object("Scalp", bm, col)
    scalp.parent = head
    scalp.hide_render = True

    # Shoulders: a flattened capsule-like block under the head.
    bm = _uv_sphere(1.0, 32, 12)
    bmesh.ops.scale(bm, vec=(0.21, 0.08, 0.08), verts=bm.verts)
    shoulders = _mesh_object("Shoulders", bm, col)
    shoulders.location = (0.0, 0.02, 1.36)
    shoulders.data.materials.append(_material("shirt", (0.2, 0.25, 0.3, 1.0)))

    hair = add_curves("Hair", groom_strands(strands, points, hair_length), scalp, 0.0006, col)
    hair.parent = head

    # Animation: the head turns left-right and nods; the shoulders shrug.
    for f in range(1, frames + 1):
        t = (f - 1) / max(frames - 1, 1)
        head.rotation_euler = (math.radians(nod_deg) * math.sin(2 * math.pi * t), 0.0,
                               math.radians(turn_deg) * math.sin(2 * math.pi * t))
        head.keyframe_insert("rotation_euler", frame=f)
        if not shoulder_rig:
            shoulders.location = (0.0, 0.02, 1.36 + shrug * math.sin(math.pi * t))
            shoulders.keyframe_insert("location", frame=f)
    objs = {"head": head, "scalp": scalp, "hair": hair, "shoulders": shoulders}
    if shoulder_rig:
        objs["rig"] = rig_shoulders(shoulders, frames, shrug, col)
    scene.frame_set(1)
    return objs


def setup_render(scene, camera_distance=0.9, resolution=(320, 240), flat=False):
    """A camera in front of the head, Workbench on the CPU (Mesa's software EGL)."""
    cam_data = bpy.data.cameras.new("Camera")
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (0.35 * camera_distance, -camera_distance, 1.55)
    direction = np.array(HEAD_CENTRE) - np.array(cam.location) + np.array((0.0, 0.0, -0.1))
    from mathutils import Vector
    cam.rotation_euler = Vector(direction).to_track_quat("-Z", "Y").to_euler()
    cam_data.lens = 40
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.display.shading.color_type = "MATERIAL"
    scene.display.shading.light = "FLAT" if flat else "STUDIO"
    scene.view_settings.view_transform = "Standard"
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.color = (0.0, 0.0, 0.0) if flat else (0.05, 0.05, 0.06)
    return cam
