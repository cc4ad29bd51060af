# SPDX-License-Identifier: GPL-3.0-or-later
# What meets the outside world: command-line tools (and later the Blender add-on, farm).
add_subdirectory(farm)
add_subdirectory(cli)
