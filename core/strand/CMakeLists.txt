# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_strand
  SOURCES strand_set.cpp resample.cpp stats.cpp
  PUBLIC_LIBS hairsr_base)
