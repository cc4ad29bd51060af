# SPDX-License-Identifier: GPL-3.0-or-later
# Strand curve formats: cyHair .hair, USC-HairSalon .data, TressFX 4 .tfx, OBJ polylines (through
# hairsr_io_mesh, i.e. assimp) and Alembic caches (their first frame, through hairsr_io_alembic).
hairsr_module(hairsr_io_curves
  SOURCES curve_formats.cpp binary_io.cpp cyhair.cpp usc_data.cpp tressfx.cpp
  PUBLIC_LIBS hairsr_strand
  PRIVATE_LIBS hairsr_io_mesh hairsr_io_alembic)
