# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(hairsr hairsr_main.cpp)
target_link_libraries(hairsr PRIVATE hairsr_strand CLI11::CLI11)
add_executable(hairsr-bake bake_main.cpp)
target_link_libraries(hairsr-bake PRIVATE hairsr_strand CLI11::CLI11)
