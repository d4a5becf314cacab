marq_add_room(capture
  SOURCES frame.cpp frame_pool.cpp frame_source.cpp mode_selection.cpp v4l2/v4l2_source.cpp replay/y4m_source.cpp replay/y4m_writer.cpp replay/still_image.cpp
          replay/raw_recording.cpp orientation/rotating_source.cpp
  PUBLIC_DEPS marq::base)

if(MARQ_WITH_LIBCAMERA)
  target_sources(marq_capture PRIVATE libcamera/libcamera_source.cpp)
  target_link_libraries(marq_capture PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(marq_capture PUBLIC MARQ_WITH_LIBCAMERA=1)
endif()
