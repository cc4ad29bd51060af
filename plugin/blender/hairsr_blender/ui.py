# SPDX-License-Identifier: GPL-3.0-or-later
"""The panel: 3D View > Sidebar > hairsr, and the cache of an imported object in Object properties."""

import bpy

from . import bake, cache_io


class HAIRSR_UL_colliders(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0):
        row = layout.row(align=True)
        row.prop(item, "object", text="")
        row.prop(item, "shape", text="")
        row.prop(item, "attach", text="")


class _Panel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "hairsr"


class HAIRSR_PT_main(_Panel, bpy.types.Panel):
    bl_label = "hairsr"

    def draw(self, context):
        s = context.scene.hairsr
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        col.prop(s, "hair_object")
        hair = s.hair_object
        if hair is not None and hair.type == "MESH":
            col.prop_search(s, "particle_system", hair, "particle_systems")
        col.prop(s, "surface_object")
        col.prop(s, "scalp_mode")
        col.prop(s, "head_source")
        if s.head_source == "OBJECT":
            col.prop(s, "head_object")
        elif s.head_source == "BONE":
            col.prop(s, "head_armature")
            if s.head_armature is not None and s.head_armature.type == "ARMATURE":
                col.prop_search(s, "head_bone", s.head_armature.data, "bones")


class HAIRSR_PT_colliders(_Panel, bpy.types.Panel):
    bl_label = "Colliders"
    bl_parent_id = "HAIRSR_PT_main"

    def draw(self, context):
        s = context.scene.hairsr
        row = self.layout.row()
        row.template_list("HAIRSR_UL_colliders", "", s, "colliders", s, "collider_index", rows=3)
        col = row.column(align=True)
        col.operator("hairsr.collider_add", icon="ADD", text="")
        col.operator("hairsr.collider_remove", icon="REMOVE", text="")
        self.layout.prop(s, "deforming_colliders")
        if s.scalp_mode != "PATCH":
            self.layout.label(text="A closed surface is also the head collider", icon="INFO")


class HAIRSR_PT_settings(_Panel, bpy.types.Panel):
    bl_label = "Simulation"
    bl_parent_id = "HAIRSR_PT_main"

    def draw(self, context):
        s = context.scene.hairsr
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        col.prop(s, "use_scene_range")
        if not s.use_scene_range:
            row = col.row(align=True)
            row.prop(s, "frame_start")
            row.prop(s, "frame_end")
        col.prop(s, "method")
        if s.method == "sr":
            col.prop(s, "model")
        if s.method in ("sr", "field"):
            col.prop(s, "field")
        col.prop(s, "groom_role")
        if s.groom_role == "DENSE" or (s.groom_role == "AUTO" and s.hair_object is not None
                                       and s.hair_object.type == "CURVES" and not s.export_guides):
            col.prop(s, "guide_ratio")
        else:
            col.prop(s, "dense_count")
        col.prop(s, "samples")
        col.prop(s, "substeps")
        if not s.export_guides:
            col.prop(s, "guide_substeps")
        col.prop(s, "hair_hair")
        col.prop(s, "export_guides")


class HAIRSR_PT_bake(_Panel, bpy.types.Panel):
    bl_label = "Bake"
    bl_parent_id = "HAIRSR_PT_main"

    def draw(self, context):
        s = context.scene.hairsr
        layout = self.layout
        col = layout.column()
        col.use_property_split = True
        col.prop(s, "folder")
        col.prop(s, "show_guides")
        col.prop(s, "hide_source")
        col.prop(s, "fallback_radius")
        if not cache_io.h5py_available():
            col.label(text="h5py not found: playback reads NumPy files from `hairsr export-npy`", icon="INFO")
        row = layout.row(align=True)
        row.operator("hairsr.export", icon="EXPORT")
        if bake.running_job() is not None or s.bake_running:
            row = layout.row()
            row.prop(s, "bake_progress", text=s.bake_status or "baking", slider=True)
            layout.label(text="Esc cancels the bake", icon="CANCEL")
        else:
            layout.operator("hairsr.bake", icon="RENDER_ANIMATION")
            if s.bake_status:
                layout.label(text=s.bake_status)
        if s.last_error:
            box = layout.box()
            for i, part in enumerate(_wrap(s.last_error, 60)):
                box.label(text=part, icon="ERROR" if i == 0 else "BLANK1")


class HAIRSR_PT_farm(_Panel, bpy.types.Panel):
    bl_label = "Bake on Farm"
    bl_parent_id = "HAIRSR_PT_main"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        s = context.scene.hairsr
        layout = self.layout
        col = layout.column()
        col.use_property_split = True
        col.use_property_decorate = False
        col.prop(s, "farm_chunk_frames")
        col.prop(s, "farm_local")
        if s.farm_local:
            col.prop(s, "farm_jobs")
        else:
            col.prop(s, "farm_partition")
            col.prop(s, "farm_account")
            col.prop(s, "farm_time")
            col.prop(s, "farm_mem")
            col.prop(s, "farm_env_script")
        col.prop(s, "farm_threads_per_task")
        col.prop(s, "farm_retries")
        col.prop(s, "farm_job_root")
        layout.operator("hairsr.farm_submit", icon="NETWORK_DRIVE")
        if s.farm_job_dir:
            col = layout.column()
            col.prop(s, "farm_job_dir")
            row = layout.row(align=True)
            row.operator("hairsr.farm_status", icon="INFO")
            row.operator("hairsr.farm_cancel", icon="CANCEL")
            layout.operator("hairsr.farm_import", icon="IMPORT")
            if s.farm_status:
                for i, part in enumerate(_wrap(s.farm_status, 60)):
                    layout.label(text=part, icon="TIME" if i == 0 else "BLANK1")


class HAIRSR_PT_cache(bpy.types.Panel):
    bl_label = "hairsr Cache"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        ob = context.object
        return ob is not None and ob.type == "CURVES" and ob.hairsr_cache.filepath

    def draw(self, context):
        link = context.object.hairsr_cache
        col = self.layout.column()
        col.prop(link, "enabled")
        col.prop(link, "filepath")
        if link.npy_folder:
            col.prop(link, "npy_folder")
        col.label(text="%d frames from frame %d, %d points (%s)" % (link.frames, link.first_frame, link.points, link.role))
        col.operator("hairsr.reload_cache", icon="FILE_REFRESH")
        if link.error:
            col.label(text=link.error, icon="ERROR")


def _wrap(text, width):
    words, lines, cur = text.split(), [], ""
    for w in words:
        if cur and len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = w
        else:
            cur = (cur + " " + w) if cur else w
    if cur:
        lines.append(cur)
    return lines or [""]


CLASSES = (HAIRSR_UL_colliders, HAIRSR_PT_main, HAIRSR_PT_colliders, HAIRSR_PT_settings, HAIRSR_PT_bake,
           HAIRSR_PT_farm, HAIRSR_PT_cache)
