hairsr_test(test_strand SOURCES test_strand_set.cpp test_resample.cpp test_motion.cpp
  LIBS hairsr_strand hairsr_scene)
