marq_add_test(test_capture SOURCES test_y4m.cpp test_still_image.cpp test_frame_pool.cpp LIBS marq::capture)
