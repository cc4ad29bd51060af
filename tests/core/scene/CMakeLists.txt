# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_scene SOURCES test_up_axis.cpp LIBS hairsr_scene)
