# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_io_scene SOURCES scene_file.cpp
  PUBLIC_LIBS hairsr_scene PRIVATE_LIBS nlohmann_json::nlohmann_json)
