# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators of the panel other than the bake: export and check, import a cache, the collider
list, re-reading a cache."""

import os

import bpy
from bpy.props import StringProperty

from . import cache_io, export, playback, prefs, tools


class HAIRSR_OT_export(bpy.types.Operator):
    """Write the hairsr scene folder (scene.json, groom, meshes, motion) and check it with `hairsr scene check`"""
    bl_idname = "hairsr.export"
    bl_label = "Export Scene"

    @classmethod
    def poll(cls, context):
        return context.scene.hairsr.hair_object is not None

    def execute(self, context):
        s = context.scene.hairsr
        s.last_error = ""
        try:
            res = export.export_scene(context, run_check=True)
        except (export.ExportError, tools.ToolError, OSError, ValueError) as e:
            s.last_error = str(e)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        for w in res.warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, "hairsr: wrote and checked %s (%d strands)" % (res.scene_path, res.strands))
        return {"FINISHED"}


class HAIRSR_OT_import_cache(bpy.types.Operator):
    """Import a hairsr curve cache (.abc) as a hair Curves object that plays back"""
    bl_idname = "hairsr.import_cache"
    bl_label = "Import hairsr Cache"
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(subtype="FILE_PATH")
    filter_glob: StringProperty(default="*.abc", options={"HIDDEN"})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        path = os.path.abspath(bpy.path.abspath(self.filepath))
        folder = os.path.dirname(path)
        npy = os.path.splitext(path)[0] + "_npy"
        try:
            if not cache_io.h5py_available() or (prefs.get(context) and prefs.get(context).playback_reader == "NPY"):
                hairsr = tools.find_hairsr(prefs.bake_executable(context))
                tools.run_tool([hairsr, "export-npy", path, "-o", npy, "--progress", "none"])
            else:
                npy = ""
            sidecar = playback.read_sidecar(folder)
            parent = bpy.data.objects.get(sidecar["parent_object"]) if sidecar else None
            name = os.path.splitext(os.path.basename(path))[0]
            ob = playback.import_cache(context, path, npy, name=name, parent=parent, sidecar=sidecar,
                                       fallback_radius=context.scene.hairsr.fallback_radius)
        except (cache_io.CacheError, tools.ToolError, OSError, RuntimeError, ValueError, KeyError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "hairsr: imported %s as %s" % (path, ob.name))
        return {"FINISHED"}


class HAIRSR_OT_reload_cache(bpy.types.Operator):
    """Re-read the active object's cache (after a new bake or a moved file)"""
    bl_idname = "hairsr.reload_cache"
    bl_label = "Reload Cache"

    @classmethod
    def poll(cls, context):
        ob = context.object
        return ob is not None and ob.type == "CURVES" and ob.hairsr_cache.filepath

    def execute(self, context):
        playback.close_all()
        playback.update_scene(context.scene)
        err = context.object.hairsr_cache.error
        if err:
            self.report({"ERROR"}, err)
            return {"CANCELLED"}
        return {"FINISHED"}


class HAIRSR_OT_collider_add(bpy.types.Operator):
    """Add the selected mesh objects (other than the hair and its surface) as colliders"""
    bl_idname = "hairsr.collider_add"
    bl_label = "Add Selected Colliders"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        s = context.scene.hairsr
        have = {c.object for c in s.colliders if c.object is not None}
        added = 0
        for ob in context.selected_objects:
            if ob.type != "MESH" or ob in have or ob == s.hair_object:
                continue
            item = s.colliders.add()
            item.object = ob
            added += 1
        if not added:
            s.colliders.add()
        s.collider_index = len(s.colliders) - 1
        return {"FINISHED"}


class HAIRSR_OT_collider_remove(bpy.types.Operator):
    """Remove the chosen collider from the list"""
    bl_idname = "hairsr.collider_remove"
    bl_label = "Remove Collider"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return len(context.scene.hairsr.colliders) > 0

    def execute(self, context):
        s = context.scene.hairsr
        s.colliders.remove(s.collider_index)
        s.collider_index = max(0, min(s.collider_index, len(s.colliders) - 1))
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(HAIRSR_OT_import_cache.bl_idname, text="hairsr cache (.abc)")


CLASSES = (HAIRSR_OT_export, HAIRSR_OT_import_cache, HAIRSR_OT_reload_cache, HAIRSR_OT_collider_add,
           HAIRSR_OT_collider_remove)


def register():
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
