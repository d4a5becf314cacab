marq_add_test(test_capture SOURCES test_y4m.cpp test_still_image.cpp test_frame_pool.cpp test_v4l2.cpp test_raw_recording.cpp LIBS marq::capture)
