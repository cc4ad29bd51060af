# SPDX-License-Identifier: GPL-3.0-or-later
# Training and evaluation of the SR network: procedural scenes, paired simulations, the training
# target, data sets (HDF5 only in sr_dataset_h5.cpp), the trainer (LibTorch only in sr_train.cpp,
# through core/sr's private network header core/sr/sr_net.h) and position-error evaluation of
# every method. Baking never links this module.
hairsr_module(hairsr_learn
  SOURCES procedural.cpp dataset_gen.cpp metrics.cpp evaluate.cpp sr_target.cpp sr_dataset.cpp sr_dataset_h5.cpp strand_data.cpp strand_data_h5.cpp sr_train.cpp sr_strand_train.cpp
  PUBLIC_LIBS hairsr_pipeline hairsr_sr
  PRIVATE_LIBS Eigen3::Eigen TBB::tbb ${TORCH_LIBRARIES} HDF5::HDF5 nlohmann_json::nlohmann_json)
set_source_files_properties(sr_train.cpp sr_strand_train.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter;-Wno-sign-compare")
