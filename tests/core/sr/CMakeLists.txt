# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_sr SOURCES test_sr_model.cpp test_sr_strand_weights.cpp LIBS hairsr_sr TBB::tbb TIMEOUT 120)
