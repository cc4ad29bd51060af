# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_upres SOURCES test_upres.cpp test_post_process.cpp LIBS hairsr_upres TBB::tbb)
