# Layers, each folder including only those below it (docs/gfx.md, "Layers"):
# paint/ (CPU pixels) <- content/, software/, kms/, egl/, widgets/; the
# backends' factory (compositor.cpp) on top.
set(_gfx_sources
  compositor.cpp draw_list.cpp
  paint/raster.cpp paint/font.cpp paint/rect_list.cpp paint/layer.cpp
  paint/triangle.cpp paint/mesh_renderer.cpp paint/video.cpp paint/software_renderer.cpp
  content/marker_scene.cpp content/marker_overlay.cpp
  scene/primitives.cpp scene/fields.cpp scene/keyframes.cpp scene/scene_graph.cpp
  scene/scene_nodes.cpp scene/scene_file.cpp scene/gltf_content.cpp scene/morph_animator.cpp
  sinks/frame_sink.cpp sinks/y4m_sink.cpp sinks/png_sink.cpp
  widgets/layout_choice.cpp)
set(_gfx_private_deps PNG::PNG)
# The compositor: and display: sections of the pipeline configuration.
list(APPEND _gfx_sources display_config.cpp)
list(APPEND _gfx_private_deps yaml-cpp)
# Scene files (scene/scene_file.cpp) and UI files (widgets/ui_file.cpp), both
# read through xml/reader.cpp; libpugixml-dev, as firmware/net.
find_package(pugixml 1.11 REQUIRED)
list(APPEND _gfx_sources xml/reader.cpp)
list(APPEND _gfx_private_deps pugixml::pugixml)
if(MARQ_WITH_GLTF)
  list(APPEND _gfx_sources scene/gltf_loader.cpp scene/gltf_images.cpp)
  list(APPEND _gfx_private_deps PkgConfig::MARQ_TINYGLTF)
else()
  list(APPEND _gfx_sources scene/gltf_unavailable.cpp)
endif()
# The widget layer's text (docs/widgets.md); libfreetype-dev.
if(MARQ_WITH_FREETYPE)
  list(APPEND _gfx_sources widgets/text.cpp widgets/image.cpp widgets/widgets.cpp
                           widgets/ui_file.cpp widgets/focus.cpp widgets/dialogs.cpp
                           widgets/screen.cpp)
  list(APPEND _gfx_private_deps PkgConfig::MARQ_FREETYPE)
else()
  list(APPEND _gfx_sources widgets/ui_unavailable.cpp)
endif()
if(MARQ_WITH_KMS)
  list(APPEND _gfx_sources kms/kms_device.cpp kms/dumb_buffer.cpp kms/page_flip.cpp
                           kms/kms_compositor.cpp kms/capture_framebuffers.cpp)
  list(APPEND _gfx_private_deps PkgConfig::MARQ_LIBDRM)
endif()
if(MARQ_WITH_EGL)
  list(APPEND _gfx_sources egl/egl_context.cpp egl/headless_egl.cpp egl/gl_program.cpp
                           egl/egl_compositor.cpp egl/rect_batch.cpp egl/dmabuf_import.cpp
                           egl/gl_layer.cpp)
  # "egl-kms": the GLES2 renderer on the display through GBM.
  if(MARQ_WITH_KMS)
    list(APPEND _gfx_sources egl/gbm_egl.cpp)
  endif()
  list(APPEND _gfx_private_deps PkgConfig::MARQ_EGL)
endif()
marq_add_room(gfx
  SOURCES ${_gfx_sources}
  PUBLIC_DEPS marq::base marq::capture
  PRIVATE_DEPS ${_gfx_private_deps})
target_compile_definitions(marq_gfx PRIVATE $<$<BOOL:${MARQ_WITH_KMS}>:MARQ_WITH_KMS>
                                            $<$<BOOL:${MARQ_WITH_EGL}>:MARQ_WITH_EGL>)
# The per-pixel loops: -O2's vectorizer (GCC 12: "very cheap" cost model)
# leaves the video background's byte-to-XRGB loop scalar; -O3 vectorizes it.
set_source_files_properties(paint/video.cpp paint/triangle.cpp PROPERTIES COMPILE_OPTIONS "-O3")
