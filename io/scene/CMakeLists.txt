# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_io_scene SOURCES scene_file.cpp
  PUBLIC_LIBS hairsr_scene PRIVATE_LIBS nlohmann_json::nlohmann_json)
# Everything a scene refers to, read through the format modules.
hairsr_module(hairsr_io_scene_data SOURCES scene_data.cpp
  PUBLIC_LIBS hairsr_io_scene PRIVATE_LIBS hairsr_io_curves hairsr_io_mesh)
