# SPDX-License-Identifier: GPL-3.0-or-later
# The Blender add-on (Python, nothing to compile) packed as installable zips in build/blender/:
#   hairsr_blender-VERSION.zip            Preferences > Add-ons > Install (Blender 3.4 and later)
#   hairsr_blender-VERSION-extension.zip  Preferences > Get Extensions > Install from Disk (4.2+)
# Build them with `cmake --build build --target hairsr_blender_zip` (part of the default build).
file(GLOB _addon_py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hairsr_blender/*.py)
list(SORT _addon_py)
set(_manifest ${CMAKE_CURRENT_SOURCE_DIR}/hairsr_blender/blender_manifest.toml)
set(_out ${PROJECT_BINARY_DIR}/blender)
set(HAIRSR_BLENDER_ZIP ${_out}/hairsr_blender-${PROJECT_VERSION}.zip CACHE INTERNAL "the add-on zip")
set(_ext_zip ${_out}/hairsr_blender-${PROJECT_VERSION}-extension.zip)

set(_in_folder "")
set(_flat "")
foreach(f ${_addon_py})
  get_filename_component(n ${f} NAME)
  list(APPEND _in_folder hairsr_blender/${n})
  list(APPEND _flat ${n})
endforeach()

add_custom_command(OUTPUT ${HAIRSR_BLENDER_ZIP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${HAIRSR_BLENDER_ZIP}
  COMMAND ${CMAKE_COMMAND} -E tar cf ${HAIRSR_BLENDER_ZIP} --format=zip -- ${_in_folder}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${_addon_py}
  COMMENT "Packing the Blender add-on")
add_custom_command(OUTPUT ${_ext_zip}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${_ext_zip}
  COMMAND ${CMAKE_COMMAND} -E tar cf ${_ext_zip} --format=zip -- blender_manifest.toml ${_flat}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/hairsr_blender
  DEPENDS ${_addon_py} ${_manifest}
  COMMENT "Packing the Blender extension")
add_custom_target(hairsr_blender_zip ALL DEPENDS ${HAIRSR_BLENDER_ZIP} ${_ext_zip})
