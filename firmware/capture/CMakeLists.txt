marq_add_room(capture
  SOURCES frame.cpp frame_pool.cpp mode_selection.cpp v4l2/v4l2_source.cpp replay/y4m_source.cpp replay/y4m_writer.cpp replay/still_image.cpp
          replay/raw_recording.cpp
  PUBLIC_DEPS marq::base)
