# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_io_image SOURCES png.cpp PUBLIC_LIBS hairsr_base PRIVATE_LIBS PNG::PNG)
