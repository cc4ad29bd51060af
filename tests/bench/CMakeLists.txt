# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_bench SOURCES test_bench.cpp
  LIBS hairsr_bench_suite hairsr_io_alembic hairsr_collide nlohmann_json::nlohmann_json TIMEOUT 300)
# The end-to-end cases run hairsr-bake and hairsr as child processes.
add_dependencies(test_bench hairsr hairsr-bake)
