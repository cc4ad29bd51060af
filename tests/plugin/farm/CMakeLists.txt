# SPDX-License-Identifier: GPL-3.0-or-later
# The farm: plans, job scripts, local runs (no scheduler needed).
hairsr_test(test_farm SOURCES test_farm.cpp LIBS hairsr_farm hairsr_io_alembic hairsr_io_curves LABELS farm)
add_dependencies(test_farm hairsr hairsr-bake hairsr-farm-step)

# Against a real Slurm: with_slurm.sh brings up a single-node cluster (installing Debian's
# slurm-wlm and munge when missing, as root; exit 77 = skipped otherwise), runs the cases with
# SLURM_CONF set, and takes the cluster down. One ctest test: the cluster is paid once.
add_executable(test_farm_slurm test_farm_slurm.cpp)
target_link_libraries(test_farm_slurm PRIVATE hairsr_farm hairsr_io_alembic hairsr_io_curves GTest::gtest GTest::gtest_main)
target_compile_definitions(test_farm_slurm PRIVATE
  HAIRSR_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  HAIRSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HAIRSR_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(test_farm_slurm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(test_farm_slurm hairsr hairsr-bake hairsr-farm-step)
add_test(NAME FarmSlurm.RealSingleNodeCluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/with_slurm.sh $<TARGET_FILE:test_farm_slurm>)
set_tests_properties(FarmSlurm.RealSingleNodeCluster PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 LABELS "farm;slurm")
