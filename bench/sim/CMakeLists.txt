# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(hairsr_bench_sim bench_sim.cpp)
target_link_libraries(hairsr_bench_sim PRIVATE hairsr_sim)
