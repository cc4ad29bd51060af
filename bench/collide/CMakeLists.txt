# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(hairsr_bench_deforming bench_deforming.cpp)
target_link_libraries(hairsr_bench_deforming PRIVATE hairsr_collide hairsr_io_mesh)
