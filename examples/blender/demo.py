# SPDX-License-Identifier: GPL-3.0-or-later
"""The hairsr Blender add-on end to end: build a small character (a head that turns and nods,
shoulders that shrug, a groom down to the shoulders), export it, bake dense hair with
hairsr-bake, import the cache, and render one frame to PNG (Workbench, CPU).

  blender -b --factory-startup -noaudio --python-exit-code 1 --python examples/blender/demo.py -- \\
      [--bin build/bin] [--out out/blender_demo] [--frame 14] [--strands 2000] [--frames 24]

(examples/blender/run_demo.sh runs it with Blender's files kept out of $HOME.) The add-on is
registered from plugin/blender for this run only; nothing is installed into Blender's
preferences. Writes OUT/character.blend (with the baked hair, which plays back when the add-on
is enabled), OUT/hairsr/Hair/ (the scene folder and dense.abc) and OUT/frame_NNNN.png.
"""

import argparse
import os
import sys
import time

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="demo.py")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"), help="folder of hairsr and hairsr-bake")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "blender_demo"))
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--frame", type=int, default=14, help="frame to render")
    ap.add_argument("--strands", type=int, default=2000, help="strands of the groom")
    ap.add_argument("--method", default="sr")
    ap.add_argument("--resolution", default="480x360")
    ap.add_argument("--shoulder-rig", action="store_true",
                    help="shoulders deformed by an armature (a deforming collider) instead of keyed")
    a = ap.parse_args(argv)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)

    # The add-on from the source tree; hairsr-bake found on PATH.
    os.environ["PATH"] = os.path.abspath(a.bin) + os.pathsep + os.environ.get("PATH", "")
    sys.path.insert(0, os.path.join(ROOT, "plugin", "blender"))
    sys.path.insert(0, HERE)
    import hairsr_blender
    import character
    hairsr_blender.register()

    objs = character.build_character(frames=a.frames, strands=a.strands, points=12, shoulder_rig=a.shoulder_rig)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "character.blend"))

    s = bpy.context.scene.hairsr
    s.hair_object = objs["hair"]
    for ob, shape in ((objs["head"], "MESH"), (objs["shoulders"], "MESH")):
        item = s.colliders.add()
        item.object, item.shape = ob, shape
    s.method = a.method
    s.guide_ratio = 0.1
    s.show_guides = True

    bpy.context.preferences.filepaths.save_version = 0  # no character.blend1 backups
    t = time.time()
    if bpy.ops.hairsr.export() != {"FINISHED"}:
        print("demo: the export failed:", s.last_error)
        sys.exit(1)
    t_export = time.time() - t
    t = time.time()
    result = bpy.ops.hairsr.bake()
    if result != {"FINISHED"}:
        print("demo: the bake failed:", s.last_error)
        sys.exit(1)
    print("demo: export and scene check %.1f s; export, bake and import %.1f s" % (t_export, time.time() - t))
    dense = bpy.data.objects["Hair hairsr"]
    scene = bpy.context.scene
    t = time.time()
    for f in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(f)
    print("demo: playback %.1f ms per frame (frame_set, %d strands, %d points)" % (
        1000 * (time.time() - t) / (scene.frame_end - scene.frame_start + 1), len(dense.data.curves),
        len(dense.data.points)))
    guides = bpy.data.objects.get("Hair hairsr guides")
    if guides is not None:
        guides.hide_render = True  # shown in the viewport, left out of the picture

    w, h = (int(x) for x in a.resolution.split("x"))
    character.setup_render(scene, resolution=(w, h))
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.compression = 100
    scene.frame_set(a.frame)
    scene.render.filepath = os.path.join(out, "frame_%04d.png" % a.frame)
    bpy.ops.render.render(write_still=True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "character.blend"))
    print("demo: wrote", scene.render.filepath)


main()
