# SPDX-License-Identifier: GPL-3.0-or-later
# The Blender add-on in a real headless Blender (Debian's 3.4). blender_setup installs Blender,
# numpy, h5py and Mesa's EGL when they are missing (scripts/setup_blender.sh, as root); then one
# ctest entry per case of addon_tests.py. Label "blender" (ctest -L blender).
add_test(NAME blender_setup COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/setup_blender.sh)
set_tests_properties(blender_setup PROPERTIES TIMEOUT 900 LABELS blender FIXTURES_SETUP blender)
set(_cases bake_h5py bake_no_h5py cancel broken_scene guides_from_blender export_variants moving_character
           farm_local)
foreach(c ${_cases})
  add_test(NAME blender_${c}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_blender_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
            ${HAIRSR_BLENDER_ZIP} ${c})
  set_tests_properties(blender_${c} PROPERTIES TIMEOUT 300 LABELS blender FIXTURES_REQUIRED blender)
endforeach()
