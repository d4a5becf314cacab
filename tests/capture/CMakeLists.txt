marq_add_test(test_capture SOURCES test_y4m.cpp test_still_image.cpp test_still_codecs.cpp test_frame_pool.cpp test_buffer_return.cpp test_v4l2.cpp test_raw_recording.cpp test_rotating_source.cpp
          test_source_factory.cpp
  LIBS marq::capture marq::synth marq::track marq_test_alloc_counter PNG::PNG)
# Against a real driver (run by the hil scenario capture-zero-copy).
marq_add_test(test_capture_device SOURCES test_capture_device.cpp
  LIBS marq::app marq_test_alloc_counter)
# Packed RGB recordings through the capture-to-track boundary (app::FrameLuma) and the frame loop.
marq_add_test(test_capture_rgb SOURCES test_packed_rgb.cpp
  LIBS marq::app marq::synth marq_test_alloc_counter)
