# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(hairsr_bench_scene bench_scene_main.cpp)
target_link_libraries(hairsr_bench_scene PRIVATE hairsr_bench_suite)
add_executable(hairsr_bench_frame_loop bench_frame_loop.cpp)
target_link_libraries(hairsr_bench_frame_loop PRIVATE hairsr_job TBB::tbb)
