marq_add_test(test_track SOURCES test_tracker.cpp test_pose.cpp
  LIBS marq::track marq::capture nlohmann_json::nlohmann_json FIXTURES synth_videos)
