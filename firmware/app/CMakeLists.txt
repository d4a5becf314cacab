# The main loop and the programs built on it.
marq_add_room(app
  SOURCES src/config.cpp src/frame_loop.cpp src/stats.cpp src/pipeline.cpp
          src/json_output.cpp src/run.cpp src/ui_input.cpp
  PUBLIC_DEPS marq::capture marq::track marq::gfx marq::net marq::hal
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
if(MARQ_WITH_DDS)
  # marqd in the shared game state (state: in the configuration).
  target_sources(marq_app PRIVATE src/device_state.cpp)
endif()

add_executable(marq src/marq_main.cpp src/command_replay.cpp src/command_track.cpp
                    src/command_synth.cpp src/command_record.cpp
                    src/command_bench.cpp src/bench_common.cpp src/bench_capture.cpp src/bench_gfx.cpp
                    src/bench_track.cpp src/bench_pose.cpp
                    src/command_gpio.cpp src/command_input.cpp)
target_link_libraries(marq PRIVATE marq::app marq::synth nlohmann_json::nlohmann_json)
target_link_libraries(marq PRIVATE marq::hal)
# `marq bench track` runs libapriltag and its pose estimator beside the marq tracker.
target_link_libraries(marq PRIVATE Apriltag::apriltag)
# `marq state` / `marq bench state`: the shared-state client (firmware/net).
target_sources(marq PRIVATE src/command_state.cpp src/bench_state.cpp)
target_link_libraries(marq PRIVATE marq::net)
target_compile_definitions(marq PRIVATE MARQ_VERSION="${PROJECT_VERSION}")

add_executable(marqd src/marqd_main.cpp)
target_link_libraries(marqd PRIVATE marq::app marq::hal)

install(TARGETS marq marqd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
