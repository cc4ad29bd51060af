# SPDX-License-Identifier: GPL-3.0-or-later
"""Baking on a farm from the panel (docs/farm.md, docs/blender.md):

- **Bake on Farm** exports the scene as the Bake button does, then starts
  `hairsr farm submit SCENE --chunk-frames N --job-dir DIR [--local -j N | Slurm options]`
  as a child process with an argument list (never a shell string), its stdout and stderr
  going to DIR.submit.log beside the job folder. The job folder is stored on the scene
  (`farm_job_dir`). On Slurm the child ends once the jobs are submitted; with *Run here* it
  runs the whole plan and ends when the shot is merged (it goes on if Blender closes).
- **Farm Status** runs `hairsr farm status DIR` and shows its text in Blender's report; the
  panel keeps a one-line summary (from `--json`).
- **Cancel Farm Job** runs `hairsr farm cancel DIR`.
- **Import Farm Result** imports the merged cache as the Bake button imports its own.
"""

import json
import os
import subprocess
import time

import bpy

from . import bake, cache_io, export, formats, playback, prefs, tools

SUBMIT_LOG_SUFFIX = ".submit.log"

# Job folder -> [Popen of its `hairsr farm submit`, scene name]: reaped by the status operator
# and by a timer, so that no child is left a zombie.
_submits = {}


class FarmError(Exception):
    """A farm command failed; the message is the tool's own one-line error."""


def _abs(path):
    return os.path.abspath(bpy.path.abspath(path))


def new_job_folder(settings, result):
    """A job folder that does not exist yet: JOB_ROOT/HAIR-YYYYmmdd-HHMMSS (JOB_ROOT the panel's
    Job folders, else farm/ in the scene folder)."""
    root = settings.farm_job_root
    if root:
        if root.startswith("//") and not bpy.data.filepath:
            raise export.ExportError("Save the .blend first (the job folders %s are relative to it), or choose an "
                                     "absolute folder" % root)
        root = _abs(root)
    else:
        root = os.path.join(result.folder, "farm")
    os.makedirs(root, exist_ok=True)
    base = os.path.join(root, "%s-%s" % (export.safe_name(result.name), time.strftime("%Y%m%d-%H%M%S")))
    path, n = base, 2
    while os.path.exists(path) or os.path.exists(path + SUBMIT_LOG_SUFFIX):
        path, n = "%s-%d" % (base, n), n + 1
    return path


def submit_args(context, scene_path, job_dir):
    """The argument list of `hairsr farm submit` for the panel's farm settings."""
    s = context.scene.hairsr
    bake_tool = prefs.bake_executable(context)
    args = [tools.find_hairsr(bake_tool), "farm", "submit", scene_path, "--chunk-frames", str(s.farm_chunk_frames),
            "--job-dir", job_dir, "--retries", str(s.farm_retries), "--bake-tool", bake_tool, "--progress", "plain"]
    if s.farm_threads_per_task > 0:
        args += ["--threads-per-task", str(s.farm_threads_per_task)]
    if s.farm_local:
        args += ["--local", "-j", str(s.farm_jobs)]
    else:
        for opt, value in (("--partition", s.farm_partition), ("--account", s.farm_account),
                           ("--time", s.farm_time), ("--mem", s.farm_mem)):
            if value.strip():
                args += [opt, value.strip()]
    if s.farm_env_script:
        script = _abs(s.farm_env_script)
        if not os.path.isfile(script):
            raise export.ExportError("Environment script %s does not exist" % script)
        args += ["--env-script", script]
    return args


def submit(context, progress=None):
    """Exports the scene and starts `hairsr farm submit`; returns (job folder, export result).
    Raises ExportError, ToolError or OSError."""
    s = context.scene.hairsr
    res = export.export_scene(context, progress=progress)
    job_dir = new_job_folder(s, res)
    args = submit_args(context, res.scene_path, job_dir)
    log_path = job_dir + SUBMIT_LOG_SUFFIX
    with open(log_path, "wb") as log:
        try:
            proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    cwd=res.folder, start_new_session=True)
        except OSError as e:
            raise tools.ToolError("cannot run %s: %s" % (args[0], e))
    _submits[job_dir] = [proc, context.scene.name]
    _ensure_timer()
    s.farm_job_dir = job_dir
    s.farm_status = "submitting" if not s.farm_local else "running here"
    return job_dir, res


def submit_process(job_dir):
    """(Popen or None, exit code or None) of this session's `hairsr farm submit` of job_dir."""
    entry = _submits.get(job_dir)
    if entry is None:
        return None, None
    return entry[0], entry[0].poll()


def _submit_error(job_dir):
    """The tool's one-line error in the submit log, or its last line."""
    try:
        with open(job_dir + SUBMIT_LOG_SUFFIX, "rb") as f:
            lines = f.read().decode("utf-8", "replace").splitlines()
    except OSError:
        return ""
    return formats.tool_error_line(lines) or (lines[-1].strip() if lines else "")


def _run(args, timeout=120):
    try:
        p = subprocess.run(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           timeout=timeout)
    except OSError as e:
        raise FarmError("cannot run %s: %s" % (args[0], e))
    except subprocess.TimeoutExpired:
        raise FarmError("%s did not answer in %d s" % (" ".join(os.path.basename(a) for a in args[:3]), timeout))
    out = p.stdout.decode("utf-8", "replace")
    err = p.stderr.decode("utf-8", "replace").splitlines()
    if p.returncode != 0:
        raise FarmError(formats.tool_error_line(err) or (err[-1] if err else "") or
                        "%s exited with code %d" % (os.path.basename(args[0]), p.returncode))
    return out


class FarmStatus:
    def __init__(self):
        self.text = ""            # `hairsr farm status` as it prints it
        self.data = None          # its --json, or None before the job folder exists
        self.summary = ""         # one line for the panel
        self.merged = False       # every shot is merged
        self.outputs = []         # the shots' merged caches
        self.submit_error = ""    # the submit (or local run) failed: its error line
        self.submitting = False   # the submit has not written the job folder yet


def status(context, job_dir):
    """Runs `hairsr farm status JOBDIR` (text and --json). Raises FarmError or ToolError."""
    hairsr = tools.find_hairsr(prefs.bake_executable(context))
    st = FarmStatus()
    proc, rc = submit_process(job_dir)
    if rc is not None and rc != 0:
        st.submit_error = _submit_error(job_dir) or "hairsr farm submit exited with code %d" % rc
    if not os.path.isfile(os.path.join(job_dir, "plan.json")):
        if proc is not None and rc is None:
            st.submitting = True
            st.summary = "submitting"
            return st
        if st.submit_error:
            st.summary = "failed: " + st.submit_error
            return st
        raise FarmError("%s is not a farm job folder (no plan.json)" % job_dir)
    st.text = _run([hairsr, "farm", "status", job_dir]).rstrip("\n")
    try:
        st.data = json.loads(_run([hairsr, "farm", "status", job_dir, "--json"]))
    except ValueError as e:
        raise FarmError("hairsr farm status --json: not JSON (%s)" % e)
    shots = st.data.get("shots", [])
    st.merged = bool(shots) and all(sh.get("merged") for sh in shots)
    st.outputs = [sh.get("output", "") for sh in shots]
    parts = []
    for sh in shots:
        if sh.get("merged"):
            parts.append("%s merged" % sh.get("shot", ""))
            continue
        c = sh.get("chunk_states", {})
        text = "%s: chunks %d/%d done" % (sh.get("shot", ""), int(c.get("done", 0)), int(sh.get("chunks", 0)))
        for k in ("running", "pending", "failed", "cancelled"):
            if int(c.get(k, 0)):
                text += ", %d %s" % (int(c[k]), k)
        for step in sh.get("steps", []):
            if step.get("stage") != "chunk" and step.get("state") in ("running", "failed", "cancelled"):
                text += "; %s %s" % (step.get("stage", ""), step.get("state"))
        parts.append(text)
    st.summary = "; ".join(parts) or "no shots"
    if st.submit_error:
        st.summary = "failed: " + st.submit_error
    elif not st.merged and st.data.get("active", 0) == 0 and proc is not None and rc == 0 \
            and st.data.get("backend") == "local":
        st.summary += " (the local run has ended)"
    return st


def update_status(context, job_dir):
    """status() and the panel's summary line."""
    st = status(context, job_dir)
    context.scene.hairsr.farm_status = st.summary
    return st


def import_result(context, job_dir):
    """Imports the merged cache of the job's (first) shot as the Bake button imports its own.
    Returns the dense Curves object."""
    s = context.scene.hairsr
    try:
        with open(os.path.join(job_dir, "plan.json")) as f:
            plan = json.load(f)
        shot = plan["shots"][0]
        scene_path, cache = shot["scene"], shot["output"]
    except (OSError, ValueError, KeyError, IndexError) as e:
        raise FarmError("%s: cannot read the job's plan.json (%s)" % (job_dir, e))
    if not os.path.isfile(cache):
        raise FarmError("%s is not merged yet (no %s): see Farm Status" % (job_dir, cache))
    folder = os.path.dirname(scene_path)
    sidecar = playback.read_sidecar(folder)
    if not sidecar:
        raise FarmError("%s has no blender.json: the scene was not exported by the add-on" % folder)
    res = export.ExportResult()
    res.folder, res.scene_path, res.cache_path = folder, scene_path, cache
    res.name = sidecar.get("hair_object", "") or export.safe_name(os.path.basename(folder))
    res.parent_name = sidecar.get("parent_object", "")
    p = prefs.get(context)
    dense_npy = ""
    if (p is not None and p.playback_reader == "NPY") or not cache_io.h5py_available():
        dense_npy = os.path.splitext(cache)[0] + "_npy"
        tools.run_tool([tools.find_hairsr(prefs.bake_executable(context)), "export-npy", cache, "-o", dense_npy,
                        "--progress", "none"])
    dense, _ = bake.import_results(context, bake.BakePlan(res, [], dense_npy, "", ""))
    return dense


# --- the timer that reaps finished submits --------------------------------------------------

def _timer():
    """Every 2 s while a submit of this session runs: when one ends, the panel says so."""
    for job_dir, entry in list(_submits.items()):
        proc, scene_name = entry[0], entry[1]
        if len(entry) > 2 or proc.poll() is None:
            continue
        entry.append("reported")
        scene = bpy.data.scenes.get(scene_name)
        if scene is not None and scene.hairsr.farm_job_dir == job_dir:
            rc = proc.returncode
            scene.hairsr.farm_status = ("submit finished: press Farm Status" if rc == 0 else
                                        "failed: " + (_submit_error(job_dir) or "exit code %d" % rc))
            _tag_redraw()
    if all(len(e) > 2 for e in _submits.values()):
        return None
    return 2.0


def _ensure_timer():
    if bpy.app.background:
        return
    if not bpy.app.timers.is_registered(_timer):
        bpy.app.timers.register(_timer, first_interval=2.0)


def _tag_redraw():
    wm = bpy.context.window_manager
    for w in wm.windows:
        for a in w.screen.areas:
            if a.type == "VIEW_3D":
                for r in a.regions:
                    if r.type == "UI":
                        r.tag_redraw()


# --- operators ------------------------------------------------------------------------------

class HAIRSR_OT_farm_submit(bpy.types.Operator):
    """Export the scene and bake it with `hairsr farm submit` (in chunks, here or on Slurm); the job folder is kept on the scene"""
    bl_idname = "hairsr.farm_submit"
    bl_label = "Bake on Farm"

    @classmethod
    def poll(cls, context):
        return bake.running_job() is None and context.scene.hairsr.hair_object is not None

    def execute(self, context):
        s = context.scene.hairsr
        s.last_error = ""
        try:
            job_dir, res = submit(context)
        except (export.ExportError, tools.ToolError, OSError, ValueError) as e:
            s.last_error = str(e)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for w in res.warnings:
            self.report({"WARNING"}, w)
        where = "here (%d steps at once)" % s.farm_jobs if s.farm_local else "to Slurm"
        self.report({"INFO"}, "hairsr: farm job %s started %s; Farm Status shows how it goes" % (job_dir, where))
        return {"FINISHED"}


class _OnFarmJob:
    """Mixin of the operators on the scene's last farm job folder: available once there is one."""

    @classmethod
    def poll(cls, context):
        return bool(context.scene.hairsr.farm_job_dir)


class HAIRSR_OT_farm_status(_OnFarmJob, bpy.types.Operator):
    """Show `hairsr farm status` of the last farm job"""
    bl_idname = "hairsr.farm_status"
    bl_label = "Farm Status"

    def execute(self, context):
        s = context.scene.hairsr
        job_dir = _abs(s.farm_job_dir)
        try:
            st = update_status(context, job_dir)
        except (FarmError, tools.ToolError) as e:
            s.farm_status = "status failed: %s" % e
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if st.submit_error:
            s.last_error = st.submit_error
            self.report({"ERROR"}, st.submit_error)
            return {"CANCELLED"}
        self.report({"INFO"}, st.text or ("hairsr: %s: %s" % (job_dir, st.summary)))
        return {"FINISHED"}


class HAIRSR_OT_farm_cancel(_OnFarmJob, bpy.types.Operator):
    """Stop every job of the last farm job folder (`hairsr farm cancel`)"""
    bl_idname = "hairsr.farm_cancel"
    bl_label = "Cancel Farm Job"

    def execute(self, context):
        s = context.scene.hairsr
        job_dir = _abs(s.farm_job_dir)
        try:
            if not os.path.isfile(os.path.join(job_dir, "plan.json")):
                proc, rc = submit_process(job_dir)
                if proc is not None and rc is None:
                    proc.terminate()
                    s.farm_status = "cancelled while submitting"
                    self.report({"WARNING"}, "hairsr: the submit of %s was stopped" % job_dir)
                    return {"FINISHED"}
                raise FarmError("%s is not a farm job folder (no plan.json)" % job_dir)
            _run([tools.find_hairsr(prefs.bake_executable(context)), "farm", "cancel", job_dir, "--progress", "none"])
            st = update_status(context, job_dir)
        except (FarmError, tools.ToolError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"WARNING"}, "hairsr: farm job %s cancelled (%s)" % (job_dir, st.summary))
        return {"FINISHED"}


class HAIRSR_OT_farm_import(_OnFarmJob, bpy.types.Operator):
    """Import the merged cache of the last farm job as the dense hair"""
    bl_idname = "hairsr.farm_import"
    bl_label = "Import Farm Result"

    def execute(self, context):
        s = context.scene.hairsr
        job_dir = _abs(s.farm_job_dir)
        try:
            dense = import_result(context, job_dir)
        except (FarmError, cache_io.CacheError, tools.ToolError, OSError, RuntimeError, ValueError) as e:
            s.last_error = "import failed: %s" % e
            self.report({"ERROR"}, s.last_error)
            return {"CANCELLED"}
        self.report({"INFO"}, "hairsr: imported the farm bake %s (%d frames) into %s" % (
            dense.hairsr_cache.filepath, dense.hairsr_cache.frames, dense.name))
        return {"FINISHED"}


CLASSES = (HAIRSR_OT_farm_submit, HAIRSR_OT_farm_status, HAIRSR_OT_farm_cancel, HAIRSR_OT_farm_import)


def unregister():
    if bpy.app.timers.is_registered(_timer):
        bpy.app.timers.unregister(_timer)
    # Submits go on without Blender (a local run finishes its plan); only their handles are dropped.
    _submits.clear()
