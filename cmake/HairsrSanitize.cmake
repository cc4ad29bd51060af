# SPDX-License-Identifier: GPL-3.0-or-later
# -DHAIRSR_SANITIZE=address,undefined (scripts/test.sh does it in build-asan/): instruments the
# io modules, core/base, the command-line tools and the tests with those sanitizers. The other
# core modules are built as usual (uninstrumented: they are not what reads files, and a second
# instrumented build of them would double the CI time). Included from tests/CMakeLists.txt,
# after every library and tool target exists.
set(HAIRSR_SANITIZE "" CACHE STRING "Sanitizers for the io/CLI test configuration (e.g. address,undefined)")
if(HAIRSR_SANITIZE)
  set(_san_flags -fsanitize=${HAIRSR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  foreach(t hairsr_base hairsr_io_alembic hairsr_io_curves hairsr_io_mesh hairsr_io_scene
            hairsr_io_scene_data hairsr_io_image hairsr_cli hairsr_cli_bench hairsr hairsr-bake)
    if(TARGET ${t})
      target_compile_options(${t} PRIVATE ${_san_flags})
    endif()
  endforeach()
  foreach(t hairsr hairsr-bake)
    if(TARGET ${t})
      target_link_options(${t} PRIVATE -fsanitize=${HAIRSR_SANITIZE})
    endif()
  endforeach()
  # Every test program (created after this) is instrumented and linked with the runtimes.
  add_compile_options(${_san_flags})
  add_link_options(-fsanitize=${HAIRSR_SANITIZE})
endif()
