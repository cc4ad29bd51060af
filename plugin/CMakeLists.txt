# SPDX-License-Identifier: GPL-3.0-or-later
# What meets the outside world: command-line tools, the Blender add-on, farm baking.
add_subdirectory(farm)
add_subdirectory(cli)
add_subdirectory(blender)
