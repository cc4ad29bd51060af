# SPDX-License-Identifier: GPL-3.0-or-later
# Fuzz harnesses, one per reader (docs/testing.md). In the normal build each is a replay
# program that ctest runs on its corpus (tests/fuzz/corpus/<target>: seeds and every crasher
# found). Configured with -DHAIRSR_FUZZ=ON and clang (scripts/fuzz.sh does it), each is a
# libFuzzer program; the compile flags (-fsanitize=fuzzer-no-link,address,undefined) then come
# from CMAKE_CXX_FLAGS so that the readers themselves are instrumented.
option(HAIRSR_FUZZ "Build the fuzz harnesses as libFuzzer programs (clang only)" OFF)
if(HAIRSR_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HAIRSR_FUZZ=ON needs clang (CC=clang CXX=clang++)")
endif()

set(_fuzz_libs_cyhair hairsr_io_curves)
set(_fuzz_libs_usc_data hairsr_io_curves)
set(_fuzz_libs_tressfx hairsr_io_curves)
set(_fuzz_libs_obj_polylines hairsr_io_curves)
set(_fuzz_libs_curve_cache hairsr_io_alembic)
set(_fuzz_libs_ogawa hairsr_io_alembic)
set(_fuzz_libs_mesh hairsr_io_mesh)
set(_fuzz_libs_scene hairsr_io_scene)

foreach(t cyhair usc_data tressfx obj_polylines curve_cache ogawa mesh scene)
  if(HAIRSR_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set(_replay_args -runs=0)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
    set(_replay_args)
  endif()
  target_link_libraries(fuzz_${t} PRIVATE ${_fuzz_libs_${t}})
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/fuzz)
  add_test(NAME fuzz_replay_${t}
           COMMAND fuzz_${t} ${_replay_args} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300 LABELS "unit;fuzz")
endforeach()

# Inputs on which libhdf5 1.10 (Debian 12) itself over-reads while decoding a damaged object
# header (AddressSanitizer reports it inside libhdf5; see docs/testing.md). hairsr cannot fix
# the library; the normal build checks that these give a clean error and no crash. They are
# not replayed under the sanitizers.
if(NOT HAIRSR_FUZZ AND NOT HAIRSR_SANITIZE)
  add_test(NAME fuzz_replay_curve_cache_hdf5_known
           COMMAND fuzz_curve_cache ${CMAKE_CURRENT_SOURCE_DIR}/hdf5_known/curve_cache)
  set_tests_properties(fuzz_replay_curve_cache_hdf5_known PROPERTIES TIMEOUT 300 LABELS "unit;fuzz")
endif()
