# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_learn SOURCES test_procedural.cpp test_features.cpp LIBS hairsr_learn TBB::tbb)
hairsr_test(test_sr_train SOURCES test_sr_train.cpp test_sr_dataset.cpp LIBS hairsr_learn TIMEOUT 120)
hairsr_test(test_strand_decoder SOURCES test_strand_decoder.cpp LIBS hairsr_learn TIMEOUT 300)
hairsr_test(test_learn_model SOURCES test_shipped_model.cpp LIBS hairsr_learn TBB::tbb TIMEOUT 300)
# Development driver (not a test): `learn_driver eval SCENES DENSE MODEL...` makes the table of docs/model.md.
add_executable(learn_driver learn_driver.cpp ${PROJECT_SOURCE_DIR}/plugin/cli/cmd_dataset.cpp ${PROJECT_SOURCE_DIR}/plugin/cli/cmd_train.cpp)
target_link_libraries(learn_driver PRIVATE hairsr_cli hairsr_learn)
