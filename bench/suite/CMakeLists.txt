# SPDX-License-Identifier: GPL-3.0-or-later
# `hairsr bench` and `hairsr compare`: held-out scenes of the procedural family, metrics that
# stream two caches, a runner that bakes every method as a child hairsr-bake, reports and plot.
hairsr_module(hairsr_bench_suite
  SOURCES bench_scenes.cpp bench_metrics.cpp bench_run.cpp
  PUBLIC_LIBS hairsr_learn hairsr_collide hairsr_scene
  PRIVATE_LIBS hairsr_job hairsr_render hairsr_io_image hairsr_io_curves hairsr_io_mesh hairsr_io_scene_data
               hairsr_io_alembic nlohmann_json::nlohmann_json TBB::tbb)
