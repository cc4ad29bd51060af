# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: where hairsr-bake is, threads, the default SR model, playback reader."""

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from . import cache_io, tools

ADDON_ID = __package__


class HairsrPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_ID

    bake_path: StringProperty(
        name="hairsr-bake", subtype="FILE_PATH", default="",
        description="The hairsr-bake executable (or its folder). Empty: bin/ beside the add-on, then PATH; "
                    "`hairsr` is taken from the same folder")
    threads: IntProperty(
        name="Threads", default=0, min=0, max=1024,
        description="Worker threads of hairsr-bake (0 = all cores); results do not depend on it")
    default_model: StringProperty(
        name="Default model", subtype="FILE_PATH", default="",
        description="SR model file used when the panel names none. Empty: the model shipped with hairsr")
    playback_reader: EnumProperty(
        name="Playback", default="AUTO",
        items=(("AUTO", "Automatic", "Read the .abc cache with h5py when it imports, else a NumPy export of it"),
               ("NPY", "NumPy export", "Always play back from `hairsr export-npy` files (no h5py needed)")),
        description="How imported caches are read frame by frame")

    def draw(self, context):
        col = self.layout.column()
        col.prop(self, "bake_path")
        try:
            col.label(text="Using " + tools.find_bake(self.bake_path), icon="CHECKMARK")
        except tools.ToolError as e:
            col.label(text=str(e), icon="ERROR")
        col.prop(self, "threads")
        col.prop(self, "default_model")
        col.prop(self, "playback_reader")
        if cache_io.h5py_available():
            col.label(text="h5py imports: caches are read directly", icon="CHECKMARK")
        else:
            col.label(text="h5py does not import: playback goes through `hairsr export-npy` files", icon="INFO")


def get(context=None):
    """The preferences, or None when the add-on is not registered under its own name."""
    context = context or bpy.context
    addon = context.preferences.addons.get(ADDON_ID)
    return addon.preferences if addon else None


def bake_executable(context=None):
    p = get(context)
    return tools.find_bake(bpy.path.abspath(p.bake_path) if p and p.bake_path else "")
