# SPDX-License-Identifier: GPL-3.0-or-later
# Training data and evaluation of the SR network: procedural scenes, paired simulations, the
# features shared by training and inference, and position-error evaluation of every method.
hairsr_module(hairsr_learn
  SOURCES procedural.cpp sr_features.cpp dataset_gen.cpp evaluate.cpp
  PUBLIC_LIBS hairsr_pipeline hairsr_sr
  PRIVATE_LIBS Eigen3::Eigen TBB::tbb)
