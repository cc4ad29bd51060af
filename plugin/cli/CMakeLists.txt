# SPDX-License-Identifier: GPL-3.0-or-later
# The command-line tools, thin front ends over the job layer (job/) and the benchmark module
# (bench/suite). hairsr_cli holds what the tools share: progress output on stderr, typed
# options, the bake request (scene once, options checked before set-up, --stats), previews.
# hairsr-bake links no training code; `hairsr` adds the data set, training and bench commands.
add_library(hairsr_cli STATIC cli_progress.cpp cli_util.cpp common_options.cpp bake_run.cpp preview_output.cpp
  run_context.cpp)
target_include_directories(hairsr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hairsr_cli PUBLIC hairsr_base hairsr_job hairsr_io_scene_data hairsr_io_alembic
  hairsr_render hairsr_io_image CLI11::CLI11 TBB::tbb)

# large_allocations.cpp: the tools' operator new (huge pages for large buffers); left out under a
# sanitizer, whose runtime owns operator new and checks that delete matches it.
set(HAIRSR_TOOL_ALLOCATOR large_allocations.cpp)
if(HAIRSR_SANITIZE)
  set(HAIRSR_TOOL_ALLOCATOR)
endif()
add_executable(hairsr-bake bake_main.cpp ${HAIRSR_TOOL_ALLOCATOR})
target_link_libraries(hairsr-bake PRIVATE hairsr_cli)

add_executable(hairsr hairsr_main.cpp ${HAIRSR_TOOL_ALLOCATOR} cmd_info.cpp cmd_convert.cpp cmd_scene.cpp cmd_sim.cpp cmd_upres.cpp cmd_gi.cpp
  cmd_dataset.cpp cmd_train.cpp cmd_bench.cpp cmd_compare.cpp cmd_export.cpp cmd_merge.cpp cmd_farm.cpp)
target_link_libraries(hairsr PRIVATE hairsr_cli hairsr_learn hairsr_bench_suite hairsr_farm hairsr_strand hairsr_io_scene
  hairsr_io_curves hairsr_io_mesh hairsr_io_image nlohmann_json::nlohmann_json)
add_dependencies(hairsr hairsr-farm-step)  # farm steps run it
