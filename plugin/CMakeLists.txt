# SPDX-License-Identifier: GPL-3.0-or-later
# What meets the outside world: command-line tools, farm baking (and later the Blender add-on).
add_subdirectory(farm)
add_subdirectory(cli)
