# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_scalp SOURCES test_scalp.cpp LIBS hairsr_scalp)
hairsr_test(test_chart_shapes SOURCES test_chart_shapes.cpp LIBS hairsr_learn hairsr_pipeline TIMEOUT 600)
