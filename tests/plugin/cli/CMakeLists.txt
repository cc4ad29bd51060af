# SPDX-License-Identifier: GPL-3.0-or-later
# Golden tests of the command-line tools: exit codes, one-line errors, no partial outputs.
hairsr_test(test_cli SOURCES test_cli.cpp LIBS hairsr_io_alembic hairsr_io_curves hairsr_strand LABELS cli)
add_dependencies(test_cli hairsr hairsr-bake)
target_compile_definitions(test_cli PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# Issue 16's input/output reproducers through the tools (damaged caches, full disks, FIFOs, ...).
hairsr_test(test_cli_inputs SOURCES test_cli_inputs.cpp LIBS HDF5::HDF5 LABELS cli TIMEOUT 600)
add_dependencies(test_cli_inputs hairsr)
target_compile_definitions(test_cli_inputs PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# Cache conversion, Ogawa, info and compare as a user runs them.
hairsr_test(test_cli_cache SOURCES test_cli_cache.cpp LIBS hairsr_io_alembic hairsr_io_curves hairsr_strand LABELS cli)
add_dependencies(test_cli_cache hairsr)
target_compile_definitions(test_cli_cache PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# `hairsr export-npy` / `import-npy` (the Blender add-on's fallback without h5py).
hairsr_test(test_export_npy SOURCES test_export_npy.cpp LIBS hairsr_io_alembic LABELS cli)
add_dependencies(test_export_npy hairsr)
target_compile_definitions(test_export_npy PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# `hairsr-bake --preview` on grooms in other units and up axes: the picture decoded and checked.
hairsr_test(test_cli_preview SOURCES test_cli_preview.cpp
  LIBS hairsr_learn hairsr_io_scene hairsr_io_mesh hairsr_io_curves hairsr_io_image LABELS cli)
add_dependencies(test_cli_preview hairsr-bake)
target_compile_definitions(test_cli_preview PRIVATE HAIRSR_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
