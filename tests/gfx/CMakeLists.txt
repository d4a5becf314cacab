marq_add_test(test_gfx SOURCES test_compositor.cpp test_sinks.cpp test_raster3d.cpp test_golden.cpp test_kms.cpp LIBS marq::gfx marq_test_alloc_counter)
# The backends' internals (rasterizer, scene builders) are tested directly.
target_include_directories(test_gfx PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# The scene graph, scene files and glTF content (docs/scene.md).
marq_add_test(test_scene SOURCES test_scene.cpp test_scene_golden.cpp LIBS marq::gfx marq_test_alloc_counter)
target_include_directories(test_scene PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# The scene: configuration key through the pipeline marq replay and marqd share.
marq_add_test(test_scene_replay SOURCES test_scene_replay.cpp LIBS marq::app FIXTURES synth_videos)
