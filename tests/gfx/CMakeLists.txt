marq_add_test(test_gfx GLES SOURCES test_compositor.cpp test_sinks.cpp test_raster3d.cpp test_golden.cpp test_kms.cpp
              test_video_colour.cpp LIBS marq::gfx marq_test_alloc_counter)
# dma-buf import or upload of the video (headless EGL on the host).
if(MARQ_WITH_EGL)
  target_sources(test_gfx PRIVATE test_egl_import.cpp)
endif()
# The backends' internals (rasterizer, scene builders) are tested directly.
target_include_directories(test_gfx PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# The KMS backend on a real display (the emulated board's vkms: hil/run
# kms-overlay); skipped without MARQ_TEST_DRM_DEVICE.
if(MARQ_WITH_KMS)
  marq_add_test(test_kms_board SOURCES test_kms_board.cpp LIBS marq::gfx marq_test_alloc_counter)
  target_include_directories(test_kms_board PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
# egl-kms with the camera's dma-bufs imported (hil/run kms-egl: vivid + vkms);
# skipped without MARQ_TEST_DRM_DEVICE and MARQ_TEST_V4L2_DEVICE.
if(MARQ_WITH_KMS AND MARQ_WITH_EGL)
  marq_add_test(test_egl_board SOURCES test_egl_board.cpp LIBS marq::gfx)
  target_include_directories(test_egl_board PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
# The scene graph, scene files and glTF content (docs/scene.md), and the XML
# attribute reader scene and UI files share.
marq_add_test(test_scene GLES SOURCES test_scene.cpp test_scene_golden.cpp test_xml_reader.cpp
              LIBS marq::gfx marq_test_alloc_counter)
target_include_directories(test_scene PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# Vertex animation (glTF morph targets) and the GL mesh/texture cache.
marq_add_test(test_morph GLES SOURCES test_morph.cpp test_morph_golden.cpp test_mesh_cache.cpp LIBS marq::gfx marq_test_alloc_counter)
target_include_directories(test_morph PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# glTF sparse accessors (Blender's morph targets) against their dense equivalent.
marq_add_test(test_gltf_sparse SOURCES test_gltf_sparse.cpp LIBS marq::gfx)
target_include_directories(test_gltf_sparse PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
# glTF images: header checks before decoding, libpng against stb_image.
if(MARQ_WITH_GLTF)
  marq_add_test(test_gltf_images SOURCES test_gltf_images.cpp
                LIBS marq::gfx PNG::PNG PkgConfig::MARQ_TINYGLTF)
  target_include_directories(test_gltf_images PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
# The scene: configuration key through the pipeline marq replay and marqd share.
marq_add_test(test_scene_replay SOURCES test_scene_replay.cpp LIBS marq::app FIXTURES synth_videos)
# The widget layer: FreeType text, UI files, layouts, compositing (docs/widgets.md).
if(MARQ_WITH_FREETYPE)
  marq_add_test(test_widgets GLES SOURCES test_widgets.cpp test_text.cpp test_widgets_golden.cpp
                LIBS marq::gfx marq_test_alloc_counter PkgConfig::MARQ_FREETYPE)
  target_include_directories(test_widgets PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
endif()
if(MARQ_WITH_FREETYPE)
  # Focus navigation's state machine on its own, over widgets without fonts.
  marq_add_test(test_ui_focus SOURCES test_ui_focus.cpp LIBS marq::gfx)
  target_include_directories(test_ui_focus PRIVATE ${PROJECT_SOURCE_DIR}/firmware/gfx)
  # Keys and taps driving the widget layer (docs/widgets.md, "Input"); the
  # app test feeds recorded evdev events through a board's real key map.
  marq_add_test(test_widgets_input SOURCES test_widgets_input.cpp
                LIBS marq::gfx marq_test_alloc_counter)
  marq_add_test(test_widgets_input_app SOURCES test_widgets_input_app.cpp
                LIBS marq::app marq_test_alloc_counter FIXTURES synth_videos)
endif()
if(MARQ_WITH_FREETYPE)
  # The ui: and display.profiling keys through the pipeline marq replay and marqd share.
  marq_add_test(test_widgets_replay SOURCES test_widgets_replay.cpp LIBS marq::app FIXTURES synth_videos)
endif()
