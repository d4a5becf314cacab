marq_add_test(test_gfx SOURCES test_compositor.cpp test_sinks.cpp test_raster3d.cpp test_golden.cpp test_kms.cpp LIBS marq::gfx marq_test_alloc_counter)
# The backends' internals (rasterizer, scene builders) are tested directly.
target_include_directories(test_gfx PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
