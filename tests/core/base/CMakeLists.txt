# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_base_atomic_file SOURCES test_atomic_file.cpp LIBS hairsr_base)
hairsr_test(test_base_vec SOURCES test_vec.cpp LIBS hairsr_base)
hairsr_test(test_base_huge_pages SOURCES test_huge_pages.cpp LIBS hairsr_base)
