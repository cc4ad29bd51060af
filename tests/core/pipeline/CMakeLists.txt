# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_pipeline SOURCES test_colliders.cpp test_groom_checks.cpp LIBS hairsr_pipeline)
