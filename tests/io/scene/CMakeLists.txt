hairsr_test(test_scene_file SOURCES test_scene_file.cpp LIBS hairsr_io_scene)
