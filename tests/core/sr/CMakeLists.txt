# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_sr SOURCES test_sr_model.cpp LIBS hairsr_sr TIMEOUT 120)
