# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_base_atomic_file SOURCES test_atomic_file.cpp LIBS hairsr_base)
