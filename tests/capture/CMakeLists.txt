marq_add_test(test_capture SOURCES test_y4m.cpp test_still_image.cpp LIBS marq::capture)
