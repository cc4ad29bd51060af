# SPDX-License-Identifier: GPL-3.0-or-later
# hairsr_module(NAME SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#   One static library per module; the repository root is the include root, so code includes
#   "core/strand/strand_set.h" and "io/alembic/curve_cache.h".
function(hairsr_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# hairsr_test(NAME SOURCES ... LIBS ... [LABELS ...])
#   A GoogleTest binary whose cases ctest sees one by one. Tests run from the build directory
#   and find fixtures through HAIRSR_TEST_DATA (tests/data) and HAIRSR_SOURCE_DIR.
function(hairsr_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HAIRSR_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    HAIRSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HAIRSR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()
