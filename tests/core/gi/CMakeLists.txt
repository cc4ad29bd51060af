# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_gi SOURCES test_geometry_image.cpp test_guides.cpp LIBS hairsr_gi)
