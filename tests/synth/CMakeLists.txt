marq_add_test(test_synth SOURCES test_synth.cpp
  LIBS marq::synth marq::capture nlohmann_json::nlohmann_json FIXTURES synth_videos)
