# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_io_mesh SOURCES test_mesh_import.cpp LIBS hairsr_io_mesh TIMEOUT 120)
