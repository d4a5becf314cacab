marq_add_room(gfx
  SOURCES compositor.cpp software/software_compositor.cpp software/raster.cpp
          software/font.cpp sinks/frame_sink.cpp sinks/y4m_sink.cpp sinks/png_sink.cpp
  PUBLIC_DEPS marq::base marq::capture marq::track
  PRIVATE_DEPS PNG::PNG)
