# SPDX-License-Identifier: GPL-3.0-or-later
# The job layer: one bake, from a parsed scene and typed options to frames in a sink, shared by
# every front end (plugin/cli's hairsr-bake and hairsr upres; the Blender add-on and farm chunks
# run hairsr-bake). It sits above core (the pipeline) and io (scene data, caches).
hairsr_module(hairsr_job
  SOURCES bake_options.cpp bake_job.cpp frame_writer.cpp guide_frames.cpp cache_sink.cpp setup_cache.cpp
  PUBLIC_LIBS hairsr_pipeline hairsr_sr hairsr_io_alembic hairsr_io_scene_data
  PRIVATE_LIBS TBB::tbb)
target_compile_definitions(hairsr_job PRIVATE HAIRSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
