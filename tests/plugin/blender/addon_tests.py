# SPDX-License-Identifier: GPL-3.0-or-later
"""The hairsr Blender add-on tested in a real Blender, headless. Run by run_blender_test.sh:

  blender -b --factory-startup -noaudio --python-exit-code 1 --python addon_tests.py -- \
      --case CASE --bin BUILD/bin --zip ADDON.zip --src SOURCE_DIR --work TMPDIR

Every case builds the small animated character of examples/blender/character.py, installs the
add-on from its zip, and drives it as an artist would (panel settings, operators), with the
real hairsr-bake. A failed check raises, which exits Blender with code 1.
"""

import argparse
import json
import os
import subprocess
import sys
import time

import bpy
import numpy as np

ARGS = None
ADDON = "hairsr_blender"


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--case", required=True)
    p.add_argument("--bin", required=True)
    p.add_argument("--zip", default="")
    p.add_argument("--src", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--blend", default="")
    p.add_argument("--reference", default="")
    return p.parse_args(argv)


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print("ok:", what)


def log(*a):
    print("[hairsr test]", *a, flush=True)


# --- set-up -----------------------------------------------------------------------------------

def install_addon():
    import addon_utils
    if ARGS.zip:
        bpy.ops.preferences.addon_install(filepath=ARGS.zip, overwrite=True)
    bpy.ops.preferences.addon_enable(module=ADDON)
    mod = sys.modules.get(ADDON)
    check(mod is not None and ADDON in bpy.context.preferences.addons, "the add-on installs from its zip and enables")
    check(os.path.realpath(mod.__file__).startswith(os.path.realpath(os.environ["BLENDER_USER_SCRIPTS"])),
          "the add-on runs from the installed copy, not the source tree")
    prefs = bpy.context.preferences.addons[ADDON].preferences
    prefs.bake_path = os.path.join(ARGS.bin, "hairsr-bake")
    prefs.threads = 2
    return addon_utils


def character(frames=12, strands=300, points=10, **kw):
    sys.path.insert(0, os.path.join(ARGS.src, "examples", "blender"))
    import character as ch
    objs = ch.build_character(frames=frames, strands=strands, points=points, **kw)
    return ch, objs


def save(name):
    path = os.path.join(ARGS.work, name)
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def panel(objs, shoulder_shape="CAPSULE", head_shape="SPHERE", **kw):
    s = bpy.context.scene.hairsr
    s.hair_object = objs["hair"]
    s.colliders.clear()
    for ob, shape in ((objs["head"], head_shape), (objs["shoulders"], shoulder_shape)):
        item = s.colliders.add()
        item.object, item.shape = ob, shape
    s.guide_ratio = 0.25
    for k, v in kw.items():
        setattr(s, k, v)
    return s


def tool(*args, timeout=300):
    """Runs a hairsr tool; returns (exit code, stderr)."""
    p = subprocess.run([os.path.join(ARGS.bin, args[0])] + list(args[1:]), stdin=subprocess.DEVNULL,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout)
    return p.returncode, p.stderr.decode()


def reference_positions(cache, folder):
    """The cache's positions through hairsr's own reader (`hairsr export-npy`), independent of
    the add-on's readers: [frames x points x 3] float32 and the first frame."""
    rc, err = tool("hairsr", "export-npy", cache, "-o", folder, "-q")
    check(rc == 0, "hairsr export-npy of the baked cache: " + err.strip())
    with open(os.path.join(folder, "meta.json")) as f:
        meta = json.load(f)
    return np.load(os.path.join(folder, "positions.npy")), meta


def positions_of(ob):
    buf = np.empty(len(ob.data.points) * 3, dtype=np.float32)
    ob.data.position_data.foreach_get("vector", buf)
    return buf.reshape(-1, 3)


def world_points(ob, local):
    m = np.array([list(r) for r in ob.matrix_world])
    return local.astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def capsule_distance(p, a, b, r):
    ab = b - a
    t = np.clip(((p - a) @ ab) / max(float(ab @ ab), 1e-30), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1) - r


def hair_pixels(path):
    img = bpy.data.images.load(path)
    px = np.empty(img.size[0] * img.size[1] * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    px = px.reshape(-1, 4)
    return int(np.sum((px[:, 0] > 0.8) & (px[:, 1] < 0.2) & (px[:, 2] < 0.2)))


def render_check(ch, dense, name):
    """Renders frame 6 (Workbench, flat colours: the hair pure red) and counts red pixels,
    then renders again with the hair hidden: the red pixels must be the hair's."""
    scene = bpy.context.scene
    ch.setup_render(scene, flat=True)
    mat = dense.data.materials[0]
    mat.diffuse_color = (1.0, 0.0, 0.0, 1.0)
    scene.frame_set(6)
    out = os.path.join(ARGS.work, name + ".png")
    scene.render.filepath = out
    t = time.time()
    bpy.ops.render.render(write_still=True)
    log("render %.2f s" % (time.time() - t))
    n = hair_pixels(out)
    total = scene.render.resolution_x * scene.render.resolution_y
    check(n > 0.005 * total, "the rendered frame shows hair: %d of %d pixels" % (n, total))
    dense.hide_render = True
    out2 = os.path.join(ARGS.work, name + "_nohair.png")
    scene.render.filepath = out2
    bpy.ops.render.render(write_still=True)
    dense.hide_render = False
    check(hair_pixels(out2) == 0, "without the hair object no pixel has the hair colour")


# --- cases --------------------------------------------------------------------------------------

def bake_and_play(no_h5py):
    """Export, scene check, bake through the operator, re-import, play back, render, reopen."""
    install_addon()
    from hairsr_blender import cache_io, playback
    check(cache_io.h5py_available() == (not no_h5py), "h5py %s" % ("blocked" if no_h5py else "imports"))
    ch, objs = character()
    save("character.blend")
    s = panel(objs, show_guides=True)

    r = bpy.ops.hairsr.export()
    check(r == {"FINISHED"}, "the Export operator finishes (it runs hairsr scene check): " + s.last_error)
    folder = os.path.join(ARGS.work, "hairsr", "Hair")
    scene_json = os.path.join(folder, "scene.json")
    rc, err = tool("hairsr", "scene", "check", scene_json)
    check(rc == 0, "hairsr scene check accepts the exported scene: " + err.strip())
    with open(scene_json) as f:
        sj = json.load(f)
    check(sj["frames"] == {"start": 1, "end": 12, "fps": 24.0}, "frame range and fps come from the scene")
    check(sj["metres_per_unit"] == 1.0, "units come from the scene")
    check(len(sj["head_motion"]["keys"]) == 12, "one head key per frame")
    check([c["attach"] for c in sj["colliders"]] == ["head", "own"], "head collider follows the head, the "
          "shoulders get their own motion")
    check(sj["upres"]["method"] == "sr" and sj["upres"]["guide_ratio"] == 0.25, "panel settings are exported")

    t = time.time()
    r = bpy.ops.hairsr.bake()
    log("bake operator %.2f s" % (time.time() - t))
    check(r == {"FINISHED"}, "the Bake operator finishes: " + s.last_error)
    cache = os.path.join(folder, "dense.abc")
    check(os.path.isfile(cache), "the bake wrote dense.abc")
    dense = bpy.data.objects.get("Hair hairsr")
    guides = bpy.data.objects.get("Hair hairsr guides")
    check(dense is not None and dense.type == "CURVES", "the dense hair is a Curves object")
    check(guides is not None and guides.type == "CURVES", "the guides are shown beside it")
    check(dense.parent == objs["scalp"], "the dense hair is parented to the scalp object")
    check(objs["hair"].hide_render and objs["hair"].hide_get(), "the source groom is hidden after the bake")
    check(dense.data.surface == objs["scalp"], "its surface is the scalp")
    check(len(dense.data.materials) == 1 and dense.data.materials[0] is not None, "it has a hair material")
    link = dense.hairsr_cache
    check(link.filepath.startswith("//"), "the cache path is stored relative to the .blend: " + link.filepath)
    reader = playback._readers[dense.name_full].reader
    check(isinstance(reader, cache_io.NpyCache if no_h5py else cache_io.H5Cache),
          "playback reads through %s" % type(reader).__name__)
    if no_h5py:
        check(link.npy_folder.startswith("//") and os.path.isfile(os.path.join(folder, "dense_npy", "meta.json")),
              "the NumPy export sits beside the cache")

    ref, meta = reference_positions(cache, os.path.join(ARGS.work, "reference_npy"))
    check(ref.shape[0] == 12 and meta["first_frame"] == 1, "the cache holds frames 1-12")
    widths = None if not meta["has_widths"] else np.load(os.path.join(ARGS.work, "reference_npy", "widths.npy"))
    if widths is not None:
        rad = np.empty(len(dense.data.points), dtype=np.float32)
        dense.data.attributes["radius"].data.foreach_get("value", rad)
        check(np.array_equal(rad, 0.5 * widths), "widths become the radius")

    scene = bpy.context.scene
    head_c = []
    sh = sj["colliders"][1]
    a0, b0 = np.array(sh["a"]), np.array(sh["b"])
    worst_inside, closest = 0.0, 1e9
    t = time.time()
    for f in list(range(1, 13)) + [7, 3]:
        scene.frame_set(f)
        p = positions_of(dense)
        check(np.array_equal(p, ref[f - 1]), "frame %d: Curves positions equal the cache's float32" % f)
        # The parent inverse puts the hair on the moving head: roots sit on the scalp.
        w = world_points(dense, p)
        counts = np.load(os.path.join(ARGS.work, "reference_npy", "curves.npy"))
        roots = w[np.concatenate(([0], np.cumsum(counts)[:-1]))]
        centre = np.array(objs["head"].matrix_world.translation)
        d = np.linalg.norm(roots - centre, axis=1)
        head_c.append(float(np.max(np.abs(d - 0.1))))
        # The shoulders' own motion reached hairsr: no dense point inside the moving capsule
        # (in the cache's own axes) beyond the collision margin.
        key = sh["motion"]["keys"][f - 1]
        off = np.array(key["translation"])
        dist = capsule_distance(p.astype(np.float64), a0 + off, b0 + off, sh["radius"])
        worst_inside = max(worst_inside, float(-dist.min()))
        closest = min(closest, float(dist.min()))
    log("14 frame steps %.3f s" % (time.time() - t))
    check(max(head_c) < 0.01, "dense roots stay on the moving scalp (worst %.4f m off)" % max(head_c))
    check(closest < 0.002, "the hair reaches the shoulders (closest point %.5f m from the capsule)" % closest)
    check(worst_inside <= 0.0005 + 1e-5, "no dense point inside the moving shoulders beyond the 0.5 mm margin "
          "(deepest %.5f m)" % worst_inside)

    render_check(ch, dense, "frame6_npy" if no_h5py else "frame6")

    # Save, reopen in a new Blender with the add-on enabled, and play back there.
    blend = save("baked.blend")
    np.save(os.path.join(ARGS.work, "ref.npy"), ref)
    env = dict(os.environ)
    cmd = [bpy.app.binary_path, "-b", blend, "--factory-startup", "-noaudio", "--addons", ADDON,
           "--python-exit-code", "1", "--python", os.path.abspath(__file__), "--", "--case",
           "reopen_no_h5py" if no_h5py else "reopen", "--bin", ARGS.bin, "--src", ARGS.src, "--work", ARGS.work,
           "--reference", os.path.join(ARGS.work, "ref.npy")]
    p = subprocess.run(cmd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       timeout=180)
    out = p.stdout.decode()
    print("\n".join("  reopen| " + l for l in out.splitlines() if l.startswith(("ok:", "[hairsr", "Traceback",
                                                                                  "AssertionError", "  "))))
    check(p.returncode == 0 and "ok: reopened" in out, "the saved .blend plays back after reopening")


def reopen(no_h5py):
    if no_h5py:
        sys.modules["h5py"] = None
    from hairsr_blender import cache_io, playback
    ref = np.load(ARGS.reference)
    dense = bpy.data.objects["Hair hairsr"]
    check(dense.hairsr_cache.enabled, "the cache link was saved")
    for f in (9, 2, 12):
        bpy.context.scene.frame_set(f)
        check(np.array_equal(positions_of(dense), ref[f - 1]), "reopened: frame %d equals the cache" % f)
    reader = playback._readers[dense.name_full].reader
    check(isinstance(reader, cache_io.NpyCache if no_h5py else cache_io.H5Cache), "reopened with the same reader")
    print("ok: reopened")


class Reports:
    def __init__(self):
        self.items = []

    def __call__(self, kind, message):
        self.items.append((sorted(kind)[0], message))
        print("report:", kind, message)


def drive_modal(session, esc_when=None, timeout=240):
    """Feeds the Bake operator's session the events Blender's modal loop would: a TIMER every
    20 ms (and ESC PRESS once `esc_when(job)` holds). Returns the final return set."""
    t0 = time.time()
    sent_esc = False
    while True:
        if esc_when is not None and not sent_esc and esc_when(session.job):
            sent_esc = True
            r = session.on_event(bpy.context, "ESC", "PRESS")
        else:
            r = session.on_event(bpy.context, "TIMER")
        if r & {"FINISHED", "CANCELLED"}:
            return r
        if time.time() - t0 > timeout:
            raise AssertionError("the modal bake did not end within %d s" % timeout)
        time.sleep(0.02)


def cancel():
    """Esc in the modal Bake operator terminates hairsr-bake mid-bake: no cache, no temporary
    file, the panel says cancelled."""
    install_addon()
    from hairsr_blender import bake
    ch, objs = character(frames=40, strands=400)
    save("character.blend")
    s = panel(objs, method="sim")
    reports = Reports()
    session = bake.BakeSession(reports)
    check(session.begin(bpy.context), "the bake starts")
    check(bake.running_job() is session.job and s.bake_running, "the panel shows a running bake")
    check(bpy.ops.hairsr.bake.poll() is False, "a second bake cannot start meanwhile")

    def mid_bake(job):
        return any(e.get("event") == "progress" and e.get("stage") == "bake" for e in job.events)

    t1 = time.time()
    r = drive_modal(session, esc_when=mid_bake)
    job = session.job
    frames_done = max(int(e.get("done", 0)) for e in job.events if e.get("stage") == "bake")
    log("cancelled after %d of 40 frames, %.2f s after the bake started" % (frames_done, time.time() - t1))
    check(r == {"CANCELLED"} and job.cancelled and not job.ok, "Esc ends the operator cancelled")
    check(frames_done < 40, "it stopped mid-bake (%d of 40 frames)" % frames_done)
    check("cancelled" in job.error, "the tool's message: " + job.error)
    check(("WARNING", "hairsr: bake cancelled; no cache was written") in reports.items, "the operator reports it")
    check(s.bake_status == "cancelled" and not s.bake_running and bake.running_job() is None, "the panel is reset")
    files = os.listdir(session.plan.result.folder)
    check("dense.abc" not in files, "no cache was written")
    check(not any(".tmp" in f for f in files), "no temporary file is left: %s" % files)
    check(bpy.data.objects.get("Hair hairsr") is None, "nothing was imported")


def run_failing(op):
    """Runs an operator that must fail. In background mode Blender turns an operator's error
    report into RuntimeError("Error: MESSAGE"); returns MESSAGE."""
    try:
        r = op()
    except RuntimeError as e:
        msg = str(e).strip()
        return msg[len("Error: "):] if msg.startswith("Error: ") else msg
    raise AssertionError("the operator did not fail: %s" % r)


def broken_scene():
    """A scene whose collider file is missing: the bake fails with hairsr-bake's one line."""
    install_addon()
    ch, objs = character()
    save("character.blend")
    s = panel(objs, shoulder_shape="MESH")
    check(bpy.ops.hairsr.export() == {"FINISHED"}, "export")
    obj = os.path.join(ARGS.work, "hairsr", "Hair", "colliders", "Shoulders.obj")
    check(os.path.isfile(obj), "the shoulders are exported as a mesh")
    os.remove(obj)
    report = run_failing(lambda: bpy.ops.hairsr.bake(reexport=False))
    check(s.last_error.startswith("hairsr-bake: error: ") and "Shoulders.obj" in s.last_error,
          "the panel shows the tool's message: " + s.last_error)
    check(report == s.last_error, "the operator reports the same line")
    check(not os.path.exists(os.path.join(ARGS.work, "hairsr", "Hair", "dense.abc")), "no cache")
    check(bpy.data.objects.get("Hair hairsr") is None, "nothing was imported")
    # Errors found before any tool runs are shown too.
    s.hair_object = None
    s.hair_object = objs["hair"]
    objs["hair"].data.surface = None
    report = run_failing(lambda: bpy.ops.hairsr.bake())
    check("has no surface mesh" in s.last_error and report == s.last_error, "a hair without surface: " + report)


def guides_from_blender():
    """The hair's own animation (here: it rides on the turning head) exported as the guide
    cache: groom role guides, guides.cache written by hairsr import-npy, baked without a guide
    simulation, and the guides shown."""
    install_addon()
    ch, objs = character(frames=8, strands=120)
    save("character.blend")
    s = panel(objs, export_guides=True, show_guides=True, dense_count=600, method="interp-ftl")
    check(bpy.ops.hairsr.export() == {"FINISHED"}, "export with guides: " + s.last_error)
    folder = os.path.join(ARGS.work, "hairsr", "Hair")
    with open(os.path.join(folder, "scene.json")) as f:
        sj = json.load(f)
    check(sj["guides"] == {"cache": "guides.abc"} and sj["upres"]["groom_role"] == "guides",
          "the scene names the guide cache and holds guides")
    rc, err = tool("hairsr", "info", os.path.join(folder, "guides.abc"))
    check(rc == 0, "hairsr reads the guide cache: " + err.strip())
    ref, meta = reference_positions(os.path.join(folder, "guides.abc"), os.path.join(ARGS.work, "g_npy"))
    check(ref.shape == (8, 1200, 3), "8 frames of 120 guides x 10 points")
    # Frame 5 in the cache equals the hair's evaluated world positions there, in hairsr axes.
    from hairsr_blender import export, formats
    bpy.context.scene.frame_set(5)
    _, pts, _ = export.read_strands(objs["hair"], bpy.context.evaluated_depsgraph_get())
    check(np.allclose(ref[4], formats.to_hairsr(pts), atol=1e-6), "guide cache frame 5 is the hair at frame 5")
    # Through the modal operator's session, as the UI runs it (timer events until done).
    from hairsr_blender import bake
    reports = Reports()
    session = bake.BakeSession(reports)
    check(session.begin(bpy.context), "the bake starts")
    r = drive_modal(session)
    check(r == {"FINISHED"}, "bake with Blender's guides: " + s.last_error)
    check(s.bake_progress == 1.0 and s.bake_status == "baked dense.abc", "the panel shows the finished bake")
    check(any(k == "INFO" and m.startswith("hairsr: baked ") for k, m in reports.items), "the operator reports it")
    progress = [e for e in session.job.events if e.get("event") == "progress"]
    check(len(progress) >= 8, "progress events were read (%d)" % len(progress))
    dense = bpy.data.objects["Hair hairsr"]
    check(dense.hairsr_cache.points == 600 * 10, "600 dense strands were grown")
    check(bpy.data.objects.get("Hair hairsr guides") is not None, "the Blender guides are shown")


class FakeLayout:
    """Stands in for UILayout when a panel is drawn without a window: every property and
    operator a panel names must exist."""

    def __init__(self, log):
        self.log = log
        self.use_property_split = self.use_property_decorate = False

    def _sub(self, *a, **k):
        return self

    row = column = box = split = _sub

    def prop(self, data, name, **k):
        if name not in data.bl_rna.properties:
            raise AssertionError("panel draws a missing property %s.%s" % (data, name))
        self.log.append(name)

    def prop_search(self, data, name, search_data, search_name, **k):
        self.prop(data, name)
        if search_name not in search_data.bl_rna.properties:
            raise AssertionError("panel searches a missing collection %s" % search_name)

    def operator(self, idname, **k):
        mod, op = idname.split(".")
        if not hasattr(getattr(bpy.ops, mod), op) or op not in dir(getattr(bpy.ops, mod)):
            raise AssertionError("panel names a missing operator " + idname)
        self.log.append(idname)

    def template_list(self, listtype, list_id, data, prop, active_data, active_prop, **k):
        if not hasattr(bpy.types, listtype):
            raise AssertionError("missing UIList " + listtype)
        self.prop(data, prop)
        self.prop(active_data, active_prop)

    def label(self, **k):
        self.log.append("label:" + k.get("text", ""))


def draw_panels(context):
    from hairsr_blender import prefs, ui
    drawn = []
    for cls in ui.CLASSES:
        if issubclass(cls, bpy.types.Panel) and (not hasattr(cls, "poll") or cls.poll(context)):
            holder = type("P", (), {"layout": FakeLayout(drawn)})()
            cls.draw(holder, context)
    prefs.HairsrPreferences.draw(_PrefsProxy(FakeLayout(drawn)), context)
    return drawn


class _PrefsProxy:
    """The preferences' draw() reads its own properties through `self`."""

    def __init__(self, layout):
        self.layout = layout
        self._p = bpy.context.preferences.addons[ADDON].preferences

    def __getattr__(self, name):
        return getattr(self._p, name)


def export_variants():
    """Export paths the bake cases do not take: legacy particle hair (co_object, never
    ParticleHairKey.co), a bone as the head, a closed surface (hairsr finds the scalp on it),
    centimetre units, a custom frame range, a static collider, hairsr-bake found on PATH,
    File > Import of a cache, and every panel drawn."""
    install_addon()
    ch, objs = character(frames=10, strands=50)
    scene = bpy.context.scene
    save("character.blend")

    # Particle hair on the scalp, the head moved by a bone, a static box, centimetres.
    bpy.data.objects.remove(objs["hair"])
    scalp = objs["scalp"]
    mod = scalp.modifiers.new("hair", "PARTICLE_SYSTEM")
    st = mod.particle_system.settings
    st.type, st.count, st.hair_length, st.hair_step = "HAIR", 80, 0.2, 7
    arm = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    b = arm.data.edit_bones.new("neck")
    b.head, b.tail = (0.0, 0.0, 1.45), (0.0, 0.0, 1.55)
    bpy.ops.object.mode_set(mode="OBJECT")
    pb = arm.pose.bones["neck"]
    pb.rotation_mode = "XYZ"
    for f, ang in ((1, 0.0), (10, 0.5)):
        pb.rotation_euler = (0.0, ang, 0.0)
        pb.keyframe_insert("rotation_euler", frame=f)
    box = bpy.data.objects.new("Box", bpy.data.meshes.new("Box"))
    import bmesh
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.1)
    bm.to_mesh(box.data)
    bm.free()
    box.location = (0.3, 0.0, 1.0)
    scene.collection.objects.link(box)
    scene.unit_settings.scale_length = 0.01

    s = scene.hairsr
    s.hair_object = scalp
    s.head_source, s.head_armature, s.head_bone = "BONE", arm, "neck"
    s.use_scene_range, s.frame_start, s.frame_end = False, 2, 9
    # A blob that grows by an animated shape key: a deforming collider over frames 2-9 only.
    blob = bpy.data.objects.new("Blob", bpy.data.meshes.new("Blob"))
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.08)
    bm.to_mesh(blob.data)
    bm.free()
    blob.location = (-0.3, 0.0, 1.0)
    scene.collection.objects.link(blob)
    blob.shape_key_add(name="Basis")
    grow = blob.shape_key_add(name="grow")
    for v in grow.data:
        v.co = v.co * 1.5
    for f, val in ((1, 0.0), (10, 1.0)):
        grow.value = val
        grow.keyframe_insert("value", frame=f)
    for ob, shape in ((objs["head"], "SPHERE"), (box, "MESH"), (blob, "MESH")):
        item = s.colliders.add()
        item.object, item.shape = ob, shape
    # hairsr-bake from PATH when the preference is empty.
    prefs = bpy.context.preferences.addons[ADDON].preferences
    prefs.bake_path = ""
    os.environ["PATH"] = ARGS.bin + os.pathsep + os.environ.get("PATH", "")
    check(bpy.ops.hairsr.export() == {"FINISHED"}, "export of particle hair on a bone-driven head: " + s.last_error)
    folder = os.path.join(ARGS.work, "hairsr", "Scalp")
    with open(os.path.join(folder, "scene.json")) as f:
        sj = json.load(f)
    check(sj["upres"]["groom_role"] == "guides", "particle hair is taken as guides")
    check(sj["metres_per_unit"] == 0.01, "centimetre units: metres_per_unit 0.01")
    check(sj["frames"]["start"] == 2 and sj["frames"]["end"] == 9, "the panel's frame range")
    check([c["attach"] for c in sj["colliders"]] == ["own", "static", "deforming"],
          "the head sphere (keyed itself, not by the bone) gets its own motion; the box is static; the blob "
          "with an animated shape key deforms")
    blob_dir = os.path.join(folder, "colliders", "Blob")
    check(sorted(os.listdir(blob_dir)) == ["Blob.%04d.obj" % f for f in range(2, 10)],
          "the blob's sequence holds the panel's frames 2-9")
    # Forced rigid, a deforming collider is exported at the first frame with a warning saying why;
    # its earlier sequence is removed. Deforming needs a mesh.
    from hairsr_blender import export
    s.colliders[2].attach = "STATIC"
    res = export.export_scene(bpy.context)
    check(any("Blob deforms" in w and "its Motion is Static" in w for w in res.warnings)
          and not os.path.exists(blob_dir), "Motion Static keeps the blob rigid, with a warning: %s" % res.warnings)
    s.colliders[2].attach, s.colliders[2].shape = "DEFORMING", "SPHERE"
    try:
        export.export_scene(bpy.context)
        raise AssertionError("a deforming sphere was exported")
    except export.ExportError as e:
        check("needs Shape Mesh" in str(e), "Motion Deforming with Shape Sphere: " + str(e))
    s.colliders[2].attach, s.colliders[2].shape = "AUTO", "MESH"
    p = subprocess.run([os.path.join(ARGS.bin, "hairsr"), "info", os.path.join(folder, "groom.hair"), "--json"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    info = json.loads(p.stdout.decode())
    check(info.get("strands") == 80 and info.get("points") == 640, "80 particle strands of 8 keys")
    # The bone's motion: a point on the bone's head (its pivot) stays, one above it turns.
    keys = sj["head_motion"]["keys"]
    check(len(keys) == 8, "8 head keys")
    from mathutils import Quaternion, Vector
    scene.frame_set(9)
    bone_world = arm.matrix_world @ pb.matrix
    scene.frame_set(2)
    bone_rest = arm.matrix_world @ pb.matrix
    x = Vector((0.02, 0.03, 1.6))
    want = bone_world @ bone_rest.inverted() @ x
    k = keys[-1]
    q = Quaternion(k["rotation_quat"])
    piv = Vector(sj["head_motion"]["pivot"])
    xh = Vector((x.x, x.z, -x.y))
    got = q @ (xh - piv) + piv + Vector(k["translation"])
    check((Vector((got.x, -got.z, got.y)) - want).length < 1e-5, "the head key at frame 9 moves points as the bone")

    # A Curves groom on the closed head: hairsr finds the scalp as faces near the roots.
    hair = ch.add_curves("Hair2", ch.groom_strands(40, 8, 0.2), objs["head"], 0.0005, scene.collection)
    hair.parent = objs["head"]
    s.hair_object, s.surface_object, s.head_source = hair, None, "SURFACE"
    s.colliders.clear()
    check(bpy.ops.hairsr.export() == {"FINISHED"}, "export on a closed surface: " + s.last_error)
    with open(os.path.join(ARGS.work, "hairsr", "Hair2", "scene.json")) as f:
        sj = json.load(f)
    check("scalp" not in sj and sj["colliders"][0]["type"] == "mesh" and sj["colliders"][0]["attach"] == "head",
          "no scalp mesh; the head is the first mesh collider and follows the head")

    # File > Import of a cache written elsewhere (no parent: the object's matrix turns hairsr's
    # Y-up into Blender's Z-up).
    abc = os.path.join(ARGS.work, "groom.abc")
    rc, err = tool("hairsr", "convert", os.path.join(folder, "groom.hair"), "-o", abc)
    check(rc == 0, "hairsr convert: " + err.strip())
    check(bpy.ops.hairsr.import_cache(filepath=abc) == {"FINISHED"}, "File > Import > hairsr cache")
    ob = bpy.data.objects["groom"]
    ref, _ = reference_positions(abc, os.path.join(ARGS.work, "groom_npy"))
    check(np.array_equal(positions_of(ob), ref[0]), "the imported cache's points equal the file's")
    from hairsr_blender import formats
    check(np.allclose(world_points(ob, positions_of(ob)), formats.to_blender(ref[0]), atol=1e-6),
          "and sit in Blender's axes")
    n_curves = len(bpy.data.hair_curves)
    check(bpy.ops.hairsr.import_cache(filepath=abc) == {"FINISHED"}, "importing it again")
    check(bpy.data.objects["groom"] == ob and "groom.001" not in bpy.data.objects
          and len(bpy.data.hair_curves) == n_curves, "replaces the object's curves instead of adding objects")
    check(np.array_equal(positions_of(ob), ref[0]), "with the same points")

    # Every panel draws with properties and operators that exist.
    bpy.context.view_layer.objects.active = ob
    drawn = draw_panels(bpy.context)
    check("hair_object" in drawn and "hairsr.bake" in drawn and "hairsr.reload_cache" in drawn
          and "bake_path" in drawn, "the panels draw (%d items)" % len(drawn))


# --- deforming colliders ---------------------------------------------------------------------

def read_obj(path):
    """Vertices [V x 3] float64 and triangles [T x 3] (0-based) of an OBJ the add-on wrote."""
    v, t = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                v.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                t.append([int(x.split("/")[0]) - 1 for x in line.split()[1:4]])
    return np.array(v, dtype=np.float64), np.array(t, dtype=np.int64)


def winding_numbers(points, verts, tris, chunk=256):
    """Generalised winding number of a closed triangle mesh at each point: about +-1 inside,
    0 outside (the sum of the triangles' solid angles / 4 pi), brute force."""
    tv = verts[tris]
    out = np.empty(len(points))
    for i in range(0, len(points), chunk):
        d = tv[None, :, :, :] - points[i:i + chunk, None, None, :]
        a, b, c = d[:, :, 0], d[:, :, 1], d[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("ntk,ntk->nt", a, np.cross(b, c))
        den = la * lb * lc + np.einsum("ntk,ntk->nt", a, b) * lc + np.einsum("ntk,ntk->nt", b, c) * la + \
            np.einsum("ntk,ntk->nt", c, a) * lb
        out[i:i + chunk] = np.arctan2(det, den).sum(axis=1) / (2.0 * np.pi)
    return out


def penetration(cache, sequence, first, last):
    """Per frame of [first, last], measured on the cache against that frame's mesh of the
    sequence (hairsr axes, scene units): (deepest sample inside the mesh, its frame, closest
    distance of any sample to the surface)."""
    from hairsr_blender import cache_io
    from mathutils.bvhtree import BVHTree
    c = cache_io.H5Cache(cache)
    try:
        info = c.info
        check(info.first_frame == first and info.frames == last - first + 1,
              "the cache holds frames %d-%d" % (first, last))
        buf = np.empty((info.points, 3), dtype=np.float32)
        deepest, deepest_frame, closest, inside_total = 0.0, first, 1e9, 0
        for f in range(first, last + 1):
            c.read(info.sample_of_frame(f), buf)
            p = buf.astype(np.float64)
            v, t = read_obj(sequence % f)
            tree = BVHTree.FromPolygons(v.tolist(), t.tolist())
            dist = np.array([tree.find_nearest(x)[3] for x in p.tolist()])
            inside = np.abs(winding_numbers(p, v, t)) > 0.5
            inside_total += int(inside.sum())
            closest = min(closest, float(dist.min()))
            if inside.any() and float(dist[inside].max()) > deepest:
                deepest, deepest_frame = float(dist[inside].max()), f
        return deepest, deepest_frame, closest, inside_total
    finally:
        c.close()


def moving_character():
    """A head with long hair over shoulders that an armature raises (they deform; the object
    itself never moves): the collider is exported as a mesh per frame, baked by hairsr-bake, and
    on every frame no dense sample of the cache is inside that frame's shoulders beyond the
    collision margin. The same scene exported rigid puts samples deep inside: the check bites."""
    install_addon()
    from hairsr_blender import export, formats
    frames = 16
    ch, objs = character(frames=frames, strands=300, points=10, shoulder_rig=True)
    save("character.blend")
    scene = bpy.context.scene
    s = panel(objs, shoulder_shape="MESH", guide_substeps=4)
    sh = objs["shoulders"]
    check(sh.animation_data is None and sh.modifiers[0].type == "ARMATURE", "the shoulders are not keyed, "
          "an armature deforms them")

    t = time.time()
    r = bpy.ops.hairsr.export()
    log("export %.2f s" % (time.time() - t))
    check(r == {"FINISHED"}, "the Export operator finishes (it runs hairsr scene check): " + s.last_error)
    folder = os.path.join(ARGS.work, "hairsr", "Hair")
    with open(os.path.join(folder, "scene.json")) as f:
        sj = json.load(f)
    col = sj["colliders"][1]
    check(col["type"] == "mesh" and col["attach"] == "deforming" and col["mesh"] == "colliders/Shoulders.obj"
          and col["sequence"] == "colliders/Shoulders/Shoulders.####.obj" and "motion" not in col,
          "the shoulders are a deforming mesh collider: rest mesh and a per-frame sequence")
    check(sj["colliders"][0]["attach"] == "head", "the head sphere still follows the head")
    check(sj["guides"] == {"substeps": 4}, "Guide substeps 4 is guides.substeps")
    seq_dir = os.path.join(folder, "colliders", "Shoulders")
    check(sorted(os.listdir(seq_dir)) == ["Shoulders.%04d.obj" % f for f in range(1, frames + 1)],
          "one OBJ per frame 1-%d, nothing else" % frames)
    seq = os.path.join(seq_dir, "Shoulders.%04d.obj")
    rest_v, rest_t = read_obj(os.path.join(folder, "colliders", "Shoulders.obj"))
    v1, t1 = read_obj(seq % 1)
    check(np.array_equal(rest_v, v1) and np.array_equal(rest_t, t1), "the rest mesh is frame 1's")
    for f in (6, 11):
        scene.frame_set(f)
        bv, bt = export.mesh_world(sh, bpy.context.evaluated_depsgraph_get())
        v, tt = read_obj(seq % f)
        check(np.allclose(v, formats.to_hairsr(bv), atol=1e-6) and np.array_equal(tt, bt),
              "frame %d's OBJ is the evaluated mesh there, in world space, hairsr axes" % f)
    scene.frame_set(1)
    moved = max(float(np.max(np.abs(read_obj(seq % f)[0] - v1))) for f in range(1, frames + 1))
    check(moved > 0.03, "the shoulders deform by up to %.3f m over the range" % moved)

    t = time.time()
    r = bpy.ops.hairsr.bake(reexport=False)
    log("bake operator (deforming collider, %d level sets) %.2f s" % (frames, time.time() - t))
    check(r == {"FINISHED"}, "the Bake operator finishes: " + s.last_error)
    cache = os.path.join(folder, "dense.abc")
    margin = sj.get("sim", {}).get("collision_margin", 0.0005) / sj["metres_per_unit"]
    deepest, at, closest, n_in = penetration(cache, seq, 1, frames)
    log("deforming: deepest sample inside %.5f m (frame %d), %d samples inside in all, closest %.5f m"
        % (deepest, at, n_in, closest))
    check(closest < 0.003, "the hair reaches the deforming shoulders (closest sample %.5f m from them)" % closest)
    check(deepest <= margin + 1e-5, "on every frame no dense sample is inside that frame's shoulders beyond the "
          "%.4f margin (deepest %.5f on frame %d)" % (margin, deepest, at))

    # Control: the same scene with the collider taken rigid (the option off) must fail the check.
    s.deforming_colliders = False
    s.folder = "//hairsr_rigid/"
    t = time.time()
    r = bpy.ops.hairsr.bake()
    log("rigid control bake %.2f s" % (time.time() - t))
    check(r == {"FINISHED"}, "the rigid control bakes: " + s.last_error)
    rigid = os.path.join(ARGS.work, "hairsr_rigid", "Hair")
    with open(os.path.join(rigid, "scene.json")) as f:
        rj = json.load(f)
    check(rj["colliders"][1]["attach"] == "static" and "sequence" not in rj["colliders"][1]
          and not os.path.exists(os.path.join(rigid, "colliders", "Shoulders")),
          "with Deforming colliders off the shoulders are exported rigid, no sequence")
    deepest_r, at_r, _, n_in_r = penetration(os.path.join(rigid, "dense.abc"), seq, 1, frames)
    log("rigid: deepest sample inside %.5f m (frame %d), %d samples inside in all" % (deepest_r, at_r, n_in_r))
    check(deepest_r > 10 * margin, "exported rigid, samples sink into the raised shoulders (deepest %.4f m on "
          "frame %d): the measure can fail" % (deepest_r, at_r))


# --- baking on a farm -------------------------------------------------------------------------

def farm_local():
    """Bake on Farm with Run here: export, `hairsr farm submit --local -j 2 --chunk-frames 3`,
    Farm Status polled until the shot is merged, the merged cache imported; it equals a whole
    hairsr-bake of the same scene. The head is a rigid mesh collider (the farm's prepare stage
    caches its level set), the shoulders a deforming one (rebuilt in every chunk)."""
    install_addon()
    from hairsr_blender import farm
    frames = 8
    ch, objs = character(frames=frames, strands=120, points=10, shoulder_rig=True)
    save("character.blend")
    s = panel(objs, shoulder_shape="MESH", head_shape="MESH", guide_substeps=4)
    s.farm_chunk_frames, s.farm_local, s.farm_jobs = 3, True, 2
    check(bpy.ops.hairsr.farm_status.poll() is False, "no status before a farm job")
    r = bpy.ops.hairsr.farm_submit()
    check(r == {"FINISHED"}, "Bake on Farm starts: " + s.last_error)
    folder = os.path.join(ARGS.work, "hairsr", "Hair")
    job = bpy.path.abspath(s.farm_job_dir)
    check(os.path.dirname(job) == os.path.join(folder, "farm"), "the job folder is stored on the scene: " + job)
    t0, deadline, polls = time.time(), time.time() + 200, 0
    while True:
        time.sleep(1.0)
        polls += 1
        try:
            r = bpy.ops.hairsr.farm_status()
        except RuntimeError as e:
            raise AssertionError("Farm Status failed: %s" % e)
        check(r == {"FINISHED"}, "Farm Status: " + s.farm_status)
        if "merged" in s.farm_status:
            break
        if time.time() > deadline:
            raise AssertionError("the farm job did not finish in 200 s: " + s.farm_status)
    log("farm job merged after %.1f s (%d status polls): %s" % (time.time() - t0, polls, s.farm_status))
    proc, rc = farm.submit_process(job)
    if rc is None:
        proc.wait(timeout=60)
    check(proc.returncode == 0, "hairsr farm submit --local exited 0")
    with open(os.path.join(folder, "scene.json")) as f:
        check([c["attach"] for c in json.load(f)["colliders"]] == ["head", "deforming"],
              "the farm bakes a rigid head mesh and deforming shoulders")
    with open(os.path.join(job, "plan.json")) as f:
        plan = json.load(f)
    chunks = [st for st in plan["shots"][0]["stages"] if st["name"] == "chunk"][0]["steps"]
    check(len(chunks) == 3 and plan["backend"] == "local", "the plan has 3 chunks of 3, 3 and 2 frames, local")
    cache = os.path.join(folder, "dense.abc")
    check(plan["shots"][0]["output"] == cache and os.path.isfile(cache), "the merged cache is the scene's output")
    with open(job + farm.SUBMIT_LOG_SUFFIX) as f:
        log("submit log: " + " | ".join(l.strip() for l in f.read().splitlines()[-2:]))

    r = bpy.ops.hairsr.farm_import()
    check(r == {"FINISHED"}, "Import Farm Result: " + s.last_error)
    dense = bpy.data.objects.get("Hair hairsr")
    check(dense is not None and dense.type == "CURVES" and dense.parent == objs["scalp"],
          "the farm's cache is the dense hair, parented to the scalp")
    check(dense.hairsr_cache.frames == frames, "it holds %d frames" % frames)
    ref, _ = reference_positions(cache, os.path.join(ARGS.work, "farm_npy"))
    bpy.context.scene.frame_set(5)
    check(np.array_equal(positions_of(dense), ref[4]), "frame 5 plays back the merged cache")

    whole = os.path.join(ARGS.work, "whole.abc")
    rc, err = tool("hairsr-bake", os.path.join(folder, "scene.json"), "-o", whole, "--progress", "none")
    check(rc == 0, "a whole hairsr-bake of the scene: " + err.strip())
    ref_whole, _ = reference_positions(whole, os.path.join(ARGS.work, "whole_npy"))
    check(np.array_equal(ref, ref_whole), "the farm's merged cache equals the whole bake, bit for bit")

    drawn = draw_panels(bpy.context)
    check(all(x in drawn for x in ("farm_chunk_frames", "hairsr.farm_submit", "hairsr.farm_status",
                                   "hairsr.farm_import", "farm_job_dir")), "the farm panel draws")
    # A second status after the end still answers, and says merged.
    check(bpy.ops.hairsr.farm_status() == {"FINISHED"} and "merged" in s.farm_status, "status after the end")

    # On Slurm (this machine has none that answers): the panel's Slurm settings reach the plan,
    # and the failed submit is reported with the tool's line.
    s.farm_local, s.farm_partition, s.farm_time, s.farm_mem = False, "short", "0:30:00", "2G"
    check(bpy.ops.hairsr.farm_submit() == {"FINISHED"}, "Bake on Farm to Slurm starts: " + s.last_error)
    job2 = bpy.path.abspath(s.farm_job_dir)
    check(job2 != job, "a new job folder per submit")
    proc, _ = farm.submit_process(job2)
    proc.wait(timeout=120)
    if proc.returncode == 0:
        log("a Slurm answered here: the submit succeeded; cancelling it")
        check(bpy.ops.hairsr.farm_cancel() == {"FINISHED"}, "Cancel Farm Job")
        return
    with open(os.path.join(job2, "plan.json")) as f:
        plan2 = json.load(f)
    check(plan2["backend"] == "slurm" and plan2["slurm"].get("partition") == "short"
          and plan2["slurm"].get("time") == "0:30:00" and plan2["slurm"].get("mem") == "2G",
          "the plan is for Slurm with the panel's partition, time and memory: %s" % plan2["slurm"])
    report = run_failing(lambda: bpy.ops.hairsr.farm_status())
    check(report.startswith("hairsr: error: ") and "sbatch" in report and s.farm_status.startswith("failed: "),
          "Farm Status reports the failed submit: " + report)


CASES = {
    "bake_h5py": lambda: bake_and_play(False),
    "bake_no_h5py": lambda: bake_and_play(True),
    "reopen": lambda: reopen(False),
    "reopen_no_h5py": lambda: reopen(True),
    "cancel": cancel,
    "broken_scene": broken_scene,
    "guides_from_blender": guides_from_blender,
    "export_variants": export_variants,
    "moving_character": moving_character,
    "farm_local": farm_local,
}


def main():
    global ARGS
    ARGS = parse_args()
    os.makedirs(ARGS.work, exist_ok=True)
    if ARGS.case == "bake_no_h5py":
        sys.modules["h5py"] = None  # `import h5py` now raises ImportError, as in official builds
    t = time.time()
    CASES[ARGS.case]()
    log("case %s passed in %.1f s" % (ARGS.case, time.time() - t))


main()
