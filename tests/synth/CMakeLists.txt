marq_add_test(test_synth SOURCES test_synth.cpp
  LIBS marq::synth marq::capture nlohmann_json::nlohmann_json FIXTURES synth_videos)
marq_add_test(test_synth_template_markers SOURCES test_synth_template_markers.cpp
  LIBS marq::synth marq::track)
