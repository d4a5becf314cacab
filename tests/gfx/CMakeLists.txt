marq_add_test(test_gfx SOURCES test_compositor.cpp test_sinks.cpp LIBS marq::gfx marq_test_alloc_counter)
