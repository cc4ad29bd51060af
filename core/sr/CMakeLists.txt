# SPDX-License-Identifier: GPL-3.0-or-later
# Strand super-resolution, inference only: the network's config and model file, the features it
# sees and the pipeline stage that runs it. LibTorch only in sr_net.cpp, linked PRIVATE so no
# public header sees it. Training (data sets, the trainer) lives in core/learn.
hairsr_module(hairsr_sr
  SOURCES sr_config.cpp sr_net.cpp sr_features.cpp sr_strand_features.cpp sr_strand_weights.cpp sr_stage.cpp
  PUBLIC_LIBS hairsr_upres
  PRIVATE_LIBS ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json TBB::tbb)
# LibTorch's headers trip -Wextra in many places; they are not ours.
set_source_files_properties(sr_net.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter;-Wno-sign-compare")
