marq_add_room(capture
  SOURCES frame.cpp buffer_return.cpp frame_pool.cpp frame_source.cpp mode_selection.cpp source_config.cpp
          source_factory.cpp camera_list.cpp v4l2/v4l2_source.cpp v4l2/v4l2_camera_list.cpp replay/y4m_source.cpp replay/y4m_writer.cpp
          replay/still_image.cpp replay/still_png.cpp
          replay/raw_recording.cpp orientation/rotating_source.cpp
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS yaml-cpp PNG::PNG)

if(MARQ_WITH_JPEG)
  target_sources(marq_capture PRIVATE replay/still_jpeg.cpp)
  target_link_libraries(marq_capture PRIVATE PkgConfig::MARQ_LIBJPEG)
  target_compile_definitions(marq_capture PUBLIC MARQ_WITH_JPEG=1)
else()
  target_sources(marq_capture PRIVATE replay/still_jpeg_unavailable.cpp)
endif()

if(MARQ_WITH_LIBCAMERA)
  target_sources(marq_capture PRIVATE libcamera/libcamera_source.cpp libcamera/open_libcamera.cpp)
  target_link_libraries(marq_capture PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(marq_capture PUBLIC MARQ_WITH_LIBCAMERA=1)
else()
  target_sources(marq_capture PRIVATE libcamera/libcamera_unavailable.cpp)
endif()
