# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_job SOURCES test_bake_job.cpp test_frame_writer.cpp LIBS hairsr_job hairsr_io_scene TIMEOUT 600)
