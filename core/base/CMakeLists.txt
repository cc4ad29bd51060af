# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_base
  SOURCES huge_pages.cpp progress.cpp transform.cpp tri_mesh.cpp atomic_file.cpp input_file.cpp
  PUBLIC_LIBS Threads::Threads)
