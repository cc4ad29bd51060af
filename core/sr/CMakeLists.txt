# SPDX-License-Identifier: GPL-3.0-or-later
# Strand super-resolution network. LibTorch only in sr_net.cpp / sr_train.cpp, HDF5 only in
# sr_dataset_h5.cpp; both linked PRIVATE so no public header sees them.
hairsr_module(hairsr_sr
  SOURCES sr_config.cpp sr_dataset.cpp sr_dataset_h5.cpp sr_net.cpp sr_train.cpp
  PUBLIC_LIBS hairsr_base
  PRIVATE_LIBS ${TORCH_LIBRARIES} HDF5::HDF5 nlohmann_json::nlohmann_json)
# LibTorch's headers trip -Wextra in many places; they are not ours.
set_source_files_properties(sr_net.cpp sr_train.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter;-Wno-sign-compare")
