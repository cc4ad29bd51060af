# SPDX-License-Identifier: GPL-3.0-or-later
# The command-line tools. hairsr_cli holds what both tools share: progress output, the scene
# run context, guide caches, the SR stage.
add_library(hairsr_cli STATIC cli_progress.cpp cli_util.cpp run_context.cpp guide_source.cpp sr_bridge.cpp
  bake_job.cpp preview_output.cpp common_options.cpp)
target_include_directories(hairsr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(hairsr_cli PRIVATE HAIRSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hairsr_cli PUBLIC hairsr_base hairsr_pipeline hairsr_learn hairsr_io_scene_data hairsr_io_alembic
  hairsr_render CLI11::CLI11 TBB::tbb)

add_executable(hairsr hairsr_main.cpp cmd_info.cpp cmd_convert.cpp cmd_scene.cpp cmd_sim.cpp cmd_upres.cpp cmd_gi.cpp
  cmd_dataset.cpp cmd_train.cpp cmd_bench.cpp cmd_compare.cpp cmd_merge.cpp cmd_farm.cpp)
target_link_libraries(hairsr PRIVATE hairsr_cli hairsr_strand hairsr_io_scene hairsr_io_curves
  hairsr_io_mesh hairsr_io_image hairsr_farm nlohmann_json::nlohmann_json)
add_dependencies(hairsr hairsr-farm-step)  # farm steps run it
add_executable(hairsr-bake bake_main.cpp)
target_link_libraries(hairsr-bake PRIVATE hairsr_cli)
# `hairsr bench` (scenes, metrics, child-process runner, reports); also used by its test.
add_library(hairsr_cli_bench STATIC bench_scenes.cpp bench_metrics.cpp bench_run.cpp)
target_link_libraries(hairsr_cli_bench PUBLIC hairsr_cli PRIVATE hairsr_learn hairsr_render hairsr_io_curves
  hairsr_io_mesh hairsr_io_scene_data nlohmann_json::nlohmann_json TBB::tbb)
target_link_libraries(hairsr PRIVATE hairsr_cli_bench)
