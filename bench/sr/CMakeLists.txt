# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(sr_bench sr_bench.cpp)
target_link_libraries(sr_bench PRIVATE hairsr_sr)
add_executable(sr_train_bench sr_train_bench.cpp)
target_link_libraries(sr_train_bench PRIVATE hairsr_learn)
