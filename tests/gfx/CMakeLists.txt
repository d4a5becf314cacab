marq_add_test(test_gfx SOURCES test_compositor.cpp test_sinks.cpp test_raster3d.cpp test_golden.cpp test_kms.cpp LIBS marq::gfx marq_test_alloc_counter)
# The backends' internals (rasterizer, scene builders) are tested directly.
target_include_directories(test_gfx PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# The KMS backend on a real display (the emulated board's vkms: hil/run
# kms-overlay); skipped without MARQ_TEST_DRM_DEVICE.
if(MARQ_WITH_KMS)
  marq_add_test(test_kms_board SOURCES test_kms_board.cpp LIBS marq::gfx)
  target_include_directories(test_kms_board PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
# The scene graph, scene files and glTF content (docs/scene.md).
marq_add_test(test_scene SOURCES test_scene.cpp test_scene_golden.cpp LIBS marq::gfx marq_test_alloc_counter)
target_include_directories(test_scene PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# Vertex animation (glTF morph targets) and the GL mesh/texture cache.
marq_add_test(test_morph SOURCES test_morph.cpp test_morph_golden.cpp test_mesh_cache.cpp LIBS marq::gfx marq_test_alloc_counter)
target_include_directories(test_morph PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# The scene: configuration key through the pipeline marq replay and marqd share.
marq_add_test(test_scene_replay SOURCES test_scene_replay.cpp LIBS marq::app FIXTURES synth_videos)
# The widget layer: FreeType text, UI files, layouts, compositing (docs/widgets.md).
if(MARQ_WITH_FREETYPE)
  marq_add_test(test_widgets SOURCES test_widgets.cpp test_text.cpp test_widgets_golden.cpp
                LIBS marq::gfx marq_test_alloc_counter PkgConfig::MARQ_FREETYPE)
  target_include_directories(test_widgets PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
if(MARQ_WITH_FREETYPE)
  # The ui: and display.profiling keys through the pipeline marq replay and marqd share.
  marq_add_test(test_widgets_replay SOURCES test_widgets_replay.cpp LIBS marq::app FIXTURES synth_videos)
endif()
