# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_job SOURCES test_bake_job.cpp test_frame_writer.cpp LIBS hairsr_job hairsr_io_scene TIMEOUT 600)
hairsr_test(test_setup_cache SOURCES test_setup_cache.cpp LIBS hairsr_job hairsr_io_scene TIMEOUT 300)
hairsr_test(test_rest_pose SOURCES test_rest_pose.cpp
  LIBS hairsr_job hairsr_learn hairsr_io_scene hairsr_io_mesh hairsr_io_curves TIMEOUT 600)
hairsr_test(test_deforming_colliders SOURCES test_deforming_colliders.cpp
  LIBS hairsr_job hairsr_io_scene hairsr_io_mesh TIMEOUT 600)
