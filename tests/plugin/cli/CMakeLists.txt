# SPDX-License-Identifier: GPL-3.0-or-later
# Golden tests of the command-line tools: exit codes, one-line errors, no partial outputs.
hairsr_test(test_cli SOURCES test_cli.cpp LIBS hairsr_io_alembic hairsr_io_curves hairsr_strand LABELS cli)
add_dependencies(test_cli hairsr hairsr-bake)
target_compile_definitions(test_cli PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# The bake's writer thread (in-process, no executables needed).
hairsr_test(test_bake_job SOURCES test_bake_job.cpp LIBS hairsr_cli hairsr_io_alembic LABELS cli)
# `hairsr export-npy` / `import-npy` (the Blender add-on's fallback without h5py).
hairsr_test(test_export_npy SOURCES test_export_npy.cpp LIBS hairsr_io_alembic LABELS cli)
add_dependencies(test_export_npy hairsr)
target_compile_definitions(test_export_npy PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
