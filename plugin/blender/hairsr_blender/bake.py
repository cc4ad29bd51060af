# SPDX-License-Identifier: GPL-3.0-or-later
"""Baking from the UI: hairsr-bake (and the follow-up tool steps) as child processes with
argument lists, their `--progress json` lines read by a thread and shown in Blender.

`BakeJob` does the work and never blocks: `poll()` drains what the children printed and
starts the next step. The modal operator polls it on a timer (Blender stays responsive) and
cancels it on Esc; `execute()` (scripts, background mode, where there is no event loop) polls
it in a loop. Cancelling terminates the child (SIGTERM): hairsr removes its temporary output
itself and exits 1.
"""

import os
import queue
import subprocess
import threading
import time

import bpy
from bpy.props import BoolProperty

from . import cache_io, export, formats, playback, prefs, tools


class Step:
    def __init__(self, label, args, output=""):
        self.label = label
        self.args = [str(a) for a in args]
        self.output = output


class BakeJob:
    KILL_AFTER_S = 15.0

    def __init__(self, steps):
        self.steps = steps
        self.index = -1
        self.proc = None
        self.lines = []        # stderr lines that were not JSON events (current step)
        self.events = []       # every JSON event, in order
        self.warnings = []
        self.fraction = 0.0    # 0..1 over all steps
        self.status = ""
        self.error = ""
        self.finished = False
        self.ok = False
        self.cancelled = False
        self._queue = None
        self._thread = None
        self._cancel_time = None
        self._eof = False
        self._done_error = ""

    # -- running ------------------------------------------------------------------------
    def start(self):
        self._next()

    def _next(self):
        self.index += 1
        if self.index >= len(self.steps):
            self.finished, self.ok = True, True
            self.fraction, self.status = 1.0, "done"
            return
        step = self.steps[self.index]
        self.lines, self._eof, self._done_error = [], False, ""
        self.status = step.label
        self._queue = queue.Queue()
        try:
            self.proc = subprocess.Popen(step.args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.PIPE)
        except OSError as e:
            self._fail("cannot run %s: %s" % (step.args[0], e))
            return
        self._thread = threading.Thread(target=self._read, args=(self.proc.stderr, self._queue), daemon=True)
        self._thread.start()

    @staticmethod
    def _read(stream, q):
        for raw in iter(stream.readline, b""):
            q.put(raw.decode("utf-8", "replace"))
        q.put(None)

    def _fail(self, msg):
        self.finished, self.ok, self.error = True, False, msg
        self.status = msg

    def _handle(self, line):
        ev = formats.parse_progress_line(line)
        if ev is None:
            if line.strip():
                self.lines.append(line.rstrip("\n"))
            return
        self.events.append(ev)
        kind = ev.get("event")
        n = max(len(self.steps), 1)
        if kind == "progress":
            total = max(int(ev.get("total", 0)), 1)
            done = min(max(int(ev.get("done", 0)), 0), total)
            self.fraction = (self.index + done / total) / n
            self.status = "%s: %s %d/%d (%.1f s)" % (self.steps[self.index].label, ev.get("stage", ""), done, total,
                                                     float(ev.get("elapsed_s", 0.0)))
        elif kind == "warning":
            self.warnings.append(ev.get("message", ""))
        elif kind == "done" and not ev.get("ok", False) and ev.get("error"):
            self._done_error = ev["error"]

    def poll(self):
        """Handles what arrived; returns True once the job has finished (ok, failed or cancelled)."""
        if self.finished:
            return True
        if self.proc is None:
            return self.finished
        while True:
            try:
                line = self._queue.get_nowait()
            except queue.Empty:
                break
            if line is None:
                self._eof = True
                break
            self._handle(line)
        if self.cancelled and self._cancel_time and self.proc.poll() is None \
                and time.monotonic() - self._cancel_time > self.KILL_AFTER_S:
            self.proc.kill()
        rc = self.proc.poll()
        if rc is None or not self._eof:
            return False
        self._thread.join(timeout=1.0)
        self.proc.stderr.close()
        if self.cancelled and rc == 0 and self.index == len(self.steps) - 1:
            # The last step had already finished when the cancel came: its result stands.
            self.cancelled = False
        elif self.cancelled:
            self.finished, self.ok = True, False
            self.error = formats.tool_error_line(self.lines) or "cancelled"
            if rc == 0 and self.steps[self.index].output:
                self.error = "cancelled after %s was written (it is complete but was not imported)" % \
                    os.path.basename(self.steps[self.index].output)
            self.status = "cancelled"
            return True
        if rc != 0:
            msg = formats.tool_error_line(self.lines) or self._done_error or \
                "%s exited with code %d" % (os.path.basename(self.steps[self.index].args[0]), rc)
            self._fail(msg)
            return True
        self._next()
        return self.finished

    def cancel(self):
        """Asks the running child to stop (SIGTERM); poll() reports the end."""
        if self.finished or self.cancelled:
            return
        self.cancelled = True
        self._cancel_time = time.monotonic()
        self.status = "cancelling"
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()

    def wait(self, timeout=None, sleep=0.05):
        t0 = time.monotonic()
        while not self.poll():
            if timeout is not None and time.monotonic() - t0 > timeout:
                self.cancel()
            time.sleep(sleep)
        return self.ok


# --- the bake as the panel runs it ----------------------------------------------------------

class BakePlan:
    """Export result, the steps to run, and what to import afterwards."""

    def __init__(self, result, steps, dense_npy, guides_cache, guides_npy):
        self.result = result
        self.steps = steps
        self.dense_npy = dense_npy
        self.guides_cache = guides_cache
        self.guides_npy = guides_npy


def plan_bake(context, reexport=True):
    """Exports the scene (or takes the folder exported before) and lists the tool steps.
    Raises ExportError or ToolError."""
    s = context.scene.hairsr
    p = prefs.get(context)
    bake = prefs.bake_executable(context)
    res = export.export_scene(context) if reexport else export.existing_export(context)
    threads = str(p.threads if p else 0)
    steps = [Step("bake", [bake, res.scene_path, "-o", res.cache_path, "--progress", "json", "--threads", threads],
                  res.cache_path)]
    guides_cache = ""
    if s.show_guides:
        if res.guides_cache:
            guides_cache = res.guides_cache
        else:
            guides_cache = os.path.join(res.folder, "guides_view.abc")
            steps.append(Step("guides", [tools.find_hairsr(bake), "sim", res.scene_path, "--guides", "-o",
                                         guides_cache, "--progress", "json", "--threads", threads], guides_cache))
    need_npy = (p is not None and p.playback_reader == "NPY") or not cache_io.h5py_available()
    dense_npy = guides_npy = ""
    if need_npy:
        hairsr = tools.find_hairsr(bake)
        dense_npy = os.path.join(res.folder, "dense_npy")
        steps.append(Step("export", [hairsr, "export-npy", res.cache_path, "-o", dense_npy, "--progress", "json"]))
        if guides_cache:
            guides_npy = os.path.splitext(guides_cache)[0] + "_npy"
            steps.append(Step("export", [hairsr, "export-npy", guides_cache, "-o", guides_npy, "--progress", "json"]))
    return BakePlan(res, steps, dense_npy, guides_cache, guides_npy)


def import_results(context, plan):
    """After a successful job: the dense hair (and guides) as Curves objects on the parent."""
    s = context.scene.hairsr
    res = plan.result
    sidecar = playback.read_sidecar(res.folder)
    parent = bpy.data.objects.get(res.parent_name)
    dense = playback.import_cache(context, res.cache_path, plan.dense_npy, name=res.name + " hairsr", parent=parent,
                                  sidecar=sidecar, role="dense", fallback_radius=s.fallback_radius)
    hair = bpy.data.objects.get(res.name)
    if s.hide_source and hair is not None and hair.type == "CURVES":
        # Particle hair lives on its emitter mesh, which stays visible.
        hair.hide_render = True
        if hair.name in context.view_layer.objects:
            hair.hide_set(True)
    guides = None
    if plan.guides_cache:
        guides = playback.import_cache(context, plan.guides_cache, plan.guides_npy, name=res.name + " hairsr guides",
                                       parent=parent, sidecar=sidecar, role="guides", color=(0.1, 0.4, 0.9, 1.0),
                                       fallback_radius=2 * s.fallback_radius)
    return dense, guides


_active = {"job": None}


def running_job():
    return _active["job"]


def _redraw(context):
    """Redraws the sidebars that show the panel, not the 3D views themselves (software GL
    makes a full viewport redraw per timer tick expensive)."""
    wm = context.window_manager
    for w in wm.windows:
        for a in w.screen.areas:
            if a.type == "VIEW_3D":
                for r in a.regions:
                    if r.type == "UI":
                        r.tag_redraw()


class BakeSession:
    """What the Bake operator does, apart from Blender's event plumbing: export, run the job,
    show its progress, handle Esc, import the result. `report(kind, message)` is the
    operator's report. The modal operator feeds it events; execute() drives it in a loop."""

    def __init__(self, report):
        self.report = report
        self.plan = None
        self.job = None
        self.changed = False

    def begin(self, context, reexport=True):
        """Exports and starts the job; returns False (after reporting) when it cannot start."""
        s = context.scene.hairsr
        s.last_error, s.bake_status = "", ""
        try:
            self.plan = plan_bake(context, reexport)
        except (export.ExportError, tools.ToolError, OSError, ValueError) as e:
            s.last_error = str(e)
            self.report({"ERROR"}, str(e))
            return False
        for w in self.plan.result.warnings:
            self.report({"WARNING"}, w)
        self.job = BakeJob(self.plan.steps)
        self.job.start()
        _active["job"] = self.job
        s.bake_running, s.bake_progress, s.bake_status = True, 0.0, "starting"
        return True

    def on_event(self, context, event_type, event_value=""):
        """One event of the modal loop. Returns the operator's return set: RUNNING_MODAL or
        PASS_THROUGH while the job runs, FINISHED or CANCELLED when it has ended."""
        if event_type == "ESC" and event_value == "PRESS":
            self.job.cancel()
        elif event_type != "TIMER":
            return {"PASS_THROUGH"}
        done = self.job.poll()
        s = context.scene.hairsr
        self.changed = s.bake_status != self.job.status or done
        if self.changed:
            s.bake_progress = self.job.fraction
            s.bake_status = self.job.status
            wm = context.window_manager
            if hasattr(wm, "progress_update"):
                wm.progress_update(int(1000 * self.job.fraction))
            if getattr(context, "workspace", None) is not None:
                context.workspace.status_text_set(None if done else "hairsr: %s   (Esc: cancel)" % self.job.status)
        if not done:
            return {"RUNNING_MODAL"} if event_type == "ESC" else {"PASS_THROUGH"}
        return self.end(context)

    def end(self, context):
        s = context.scene.hairsr
        job = self.job
        _active["job"] = None
        s.bake_running, s.bake_progress = False, job.fraction
        if job.ok:
            try:
                dense, _ = import_results(context, self.plan)
            except (cache_io.CacheError, tools.ToolError, OSError, RuntimeError, ValueError) as e:
                s.last_error = "import failed: %s" % e
                s.bake_status = s.last_error
                self.report({"ERROR"}, s.last_error)
                return {"CANCELLED"}
            s.bake_status = "baked %s" % os.path.basename(self.plan.result.cache_path)
            self.report({"INFO"}, "hairsr: baked %s (%d frames) into %s" % (
                self.plan.result.cache_path, dense.hairsr_cache.frames, dense.name))
            return {"FINISHED"}
        if job.cancelled:
            s.bake_status = "cancelled"
            self.report({"WARNING"}, "hairsr: bake cancelled; no cache was written")
            return {"CANCELLED"}
        s.last_error = job.error
        s.bake_status = "failed"
        self.report({"ERROR"}, job.error)
        return {"CANCELLED"}

    def abort(self):
        """Blender closes the operator (file load, quit): stop the child as well."""
        if self.job is not None and not self.job.finished:
            self.job.cancel()
            self.job.wait(timeout=BakeJob.KILL_AFTER_S)
        _active["job"] = None


class HAIRSR_OT_bake(bpy.types.Operator):
    """Export the scene, bake dense hair with hairsr-bake, and import it (Esc cancels)"""
    bl_idname = "hairsr.bake"
    bl_label = "Bake Dense Hair"
    bl_options = {"REGISTER"}

    reexport: BoolProperty(name="Export first", default=True,
                           description="Export the scene before baking (off: bake the folder as it is, "
                                       "e.g. a scene.json edited by hand)")

    @classmethod
    def poll(cls, context):
        return running_job() is None and context.scene.hairsr.hair_object is not None

    def execute(self, context):
        # Scripts and background mode: no event loop, so the job is polled here.
        self.session = BakeSession(self.report)
        if not self.session.begin(context, self.reexport):
            return {"CANCELLED"}
        while not self.session.job.poll():
            time.sleep(0.05)
        return self.session.end(context)

    def invoke(self, context, event):
        if context.window is None or bpy.app.background:
            return self.execute(context)
        self.session = BakeSession(self.report)
        if not self.session.begin(context, self.reexport):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 1000)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        result = self.session.on_event(context, event.type, event.value)
        if "FINISHED" in result or "CANCELLED" in result:
            wm = context.window_manager
            wm.event_timer_remove(self._timer)
            wm.progress_end()
        if self.session.changed:
            _redraw(context)
        return result

    def cancel(self, context):
        self.session.abort()
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()


CLASSES = (HAIRSR_OT_bake,)
