# SPDX-License-Identifier: GPL-3.0-or-later
"""A manual check of the Bake operator in Blender's real event loop (a window, not -b), not
part of ctest: under a virtual display with software GL the loop's pace depends on the
machine's load, so whether Esc lands mid-bake cannot be promised. It invokes the operator as
a click would, presses Esc (event simulation) once the bake reports a frame, checks that no
cache was written, then bakes a short scene through the UI to the end, and prints the gaps
between timer ticks (how responsive the UI stayed). Needs xvfb (apt-get install xvfb xauth):

  xvfb-run -a -s "-screen 0 1024x768x24" blender --factory-startup -noaudio --enable-event-simulate \\
      -p 0 0 640 480 --python tests/plugin/blender/ui_modal_check.py -- --bin build/bin --work /tmp/ui_check

(with HOME, XDG_CACHE_HOME, BLENDER_USER_CONFIG and BLENDER_USER_SCRIPTS pointing at a
temporary folder, and the add-on installed or linked into $BLENDER_USER_SCRIPTS/addons).
Exits 0 when both parts behaved.
"""

import argparse
import os
import sys
import time

import addon_utils
import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "examples", "blender"))
import character  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--bin", required=True)
ap.add_argument("--work", required=True)
ARGS = ap.parse_args(argv)
state = {"phase": "setup", "ok": [], "ticks": []}


def say(*a):
    print("[ui check]", *a, flush=True)


def done(code):
    for ph in ("idle", "running", "baking"):
        ts = [t for t, p in state["ticks"] if p == ph]
        if len(ts) > 1:
            g = np.diff(ts)
            say("%s: %d timer ticks (asked every 50 ms), gap median %.3f s, max %.3f s" % (ph, len(ts), np.median(g),
                                                                                           g.max()))
    sys.stdout.flush()
    os._exit(code)


def view3d():
    win = bpy.context.window_manager.windows[0]
    areas = [a for a in win.screen.areas if a.type == "VIEW_3D"] or list(win.screen.areas)
    return win, areas[0]


def invoke_bake():
    win, area = view3d()
    with bpy.context.temp_override(window=win, area=area):
        return bpy.ops.hairsr.bake("INVOKE_DEFAULT")


def step():
    if state["phase"] == "setup":
        addon_utils.enable("hairsr_blender", default_set=True)
        bpy.context.preferences.addons["hairsr_blender"].preferences.bake_path = os.path.join(ARGS.bin, "hairsr-bake")
        objs = character.build_character(frames=40, strands=400, points=10)
        os.makedirs(ARGS.work, exist_ok=True)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.join(ARGS.work, "character.blend"))
        s = bpy.context.scene.hairsr
        s.hair_object = objs["hair"]
        for ob, shape in ((objs["head"], "SPHERE"), (objs["shoulders"], "CAPSULE")):
            item = s.colliders.add()
            item.object, item.shape = ob, shape
        s.method = "sim"
        state.update(phase="idle", t=time.time())
        return 0.05
    from hairsr_blender import bake
    s = bpy.context.scene.hairsr
    folder = os.path.join(ARGS.work, "hairsr", "Hair")
    if state["phase"] == "idle":
        if time.time() - state["t"] > 4.0:
            say("invoke:", invoke_bake())
            state.update(phase="running", t=time.time())
        return 0.05
    if state["phase"] == "running":
        job = bake.running_job()
        if job is not None and any(e.get("stage") == "bake" for e in job.events):
            say("pressing Esc at:", s.bake_status)
            win, _ = view3d()
            win.event_simulate(type="ESC", value="PRESS")
            win.event_simulate(type="ESC", value="RELEASE")
            state.update(phase="cancelling", t=time.time())
        elif time.time() - state["t"] > 120:
            say("no progress in 120 s")
            done(1)
        return 0.05
    if state["phase"] == "cancelling":
        if bake.running_job() is None:
            files = os.listdir(folder)
            ok = s.bake_status == "cancelled" and "dense.abc" not in files
            say("after Esc (%.2f s): status %r, files %s -> %s" % (time.time() - state["t"], s.bake_status, files,
                                                                 "ok" if ok else "FAILED"))
            state["ok"].append(ok)
            s.method = "interp-ftl"
            bpy.context.scene.frame_end = 8
            say("invoke:", invoke_bake())
            state.update(phase="baking", t=time.time())
        return 0.05
    if state["phase"] == "baking":
        if bake.running_job() is None:
            ok = s.bake_status == "baked dense.abc" and bpy.data.objects.get("Hair hairsr") is not None
            say("bake through the UI (%.2f s): status %r, error %r -> %s" % (time.time() - state["t"], s.bake_status,
                                                                           s.last_error, "ok" if ok else "FAILED"))
            state["ok"].append(ok)
            done(0 if all(state["ok"]) and len(state["ok"]) == 2 else 1)
        return 0.05


def tick():
    state["ticks"].append((time.time(), state["phase"]))
    try:
        return step()
    except Exception:
        import traceback
        traceback.print_exc()
        done(1)


bpy.app.timers.register(tick, first_interval=1.0)
