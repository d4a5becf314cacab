marq_add_room(synth
  SOURCES src/board_renderer.cpp src/camera_path.cpp src/recorder.cpp src/frame_stamp.cpp
          src/bench_scenes.cpp src/demo_video.cpp
  PUBLIC_DEPS marq::base marq::capture
  PRIVATE_DEPS marq::track Apriltag::apriltag nlohmann_json::nlohmann_json)
