# SPDX-License-Identifier: GPL-3.0-or-later
#
# hairsr Blender add-on: export a groom and its character to a hairsr scene, bake dense hair
# with hairsr-bake, and play the dense cache back as a hair Curves object.
#
# This program is free software: you can redistribute it and/or modify it under the terms of
# the GNU General Public License as published by the Free Software Foundation, either version 3
# of the License, or (at your option) any later version. This program is distributed in the
# hope that it will be useful, but WITHOUT ANY WARRANTY; without even the implied warranty of
# MERCHANTABILITY or FITNESS FOR A PARTICULAR PURPOSE. See the GNU General Public License for
# more details. You should have received a copy of the GNU General Public License along with
# this program. If not, see <https://www.gnu.org/licenses/>.

bl_info = {
    "name": "hairsr",
    "author": "hairsr developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > hairsr; File > Import > hairsr cache",
    "description": "Dense hair from a guide simulation: export, bake with hairsr-bake, play the cache back",
    "category": "Physics",
}

import bpy

from . import bake, farm, ops, playback, prefs, props, ui

_CLASSES = (prefs.HairsrPreferences,) + ops.CLASSES + bake.CLASSES + farm.CLASSES + ui.CLASSES


def register():
    props.register()
    for c in _CLASSES:
        bpy.utils.register_class(c)
    ops.register()
    playback.register()


def unregister():
    running = bake.running_job()
    if running is not None:
        running.cancel()
        running.wait(timeout=bake.BakeJob.KILL_AFTER_S)
    farm.unregister()
    playback.unregister()
    ops.unregister()
    for c in reversed(_CLASSES):
        bpy.utils.unregister_class(c)
    props.unregister()
