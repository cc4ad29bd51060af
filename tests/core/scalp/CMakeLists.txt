# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_scalp SOURCES test_scalp.cpp LIBS hairsr_scalp)
