# SPDX-License-Identifier: GPL-3.0-or-later
add_library(hairsr_cli STATIC cli_progress.cpp)
target_include_directories(hairsr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hairsr_cli PUBLIC hairsr_base CLI11::CLI11)

add_executable(hairsr hairsr_main.cpp cmd_info.cpp cmd_convert.cpp cmd_scene.cpp)
target_link_libraries(hairsr PRIVATE hairsr_cli hairsr_strand hairsr_io_scene hairsr_io_curves
  hairsr_io_mesh hairsr_io_alembic nlohmann_json::nlohmann_json)
add_executable(hairsr-bake bake_main.cpp)
target_link_libraries(hairsr-bake PRIVATE hairsr_cli)
