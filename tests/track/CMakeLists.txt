marq_add_test(test_track SOURCES test_tracker.cpp test_pose.cpp test_square_pose.cpp
  LIBS marq::track marq::capture nlohmann_json::nlohmann_json FIXTURES synth_videos)
marq_add_test(test_marq_tracker SOURCES test_marq_tracker.cpp
  LIBS marq::track marq::capture marq::synth Apriltag::apriltag nlohmann_json::nlohmann_json
       marq_test_alloc_counter
  FIXTURES synth_videos)
marq_add_test(test_track_layers SOURCES test_board.cpp test_board_yaml.cpp test_luma_convert.cpp
  test_pose_filter.cpp
  test_undistortion_map.cpp
  LIBS marq::track marq::synth marq_test_alloc_counter)
marq_add_test(test_template_markers SOURCES test_template_markers.cpp
  LIBS marq::track marq_test_alloc_counter)
marq_add_test(test_board_templates SOURCES test_board_templates.cpp
  LIBS marq::track marq::synth)

# The marq tracker's detection and fixed-point pose hold no floating point.
find_program(MARQ_AARCH64_CXX NAMES aarch64-linux-gnu-g++)
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(MARQ_AARCH64_CXX "${CMAKE_CXX_COMPILER}")
endif()
add_test(NAME lint_track_fixed_point_without_float
  COMMAND ${CMAKE_COMMAND} "-DCOMPILER=${MARQ_AARCH64_CXX}" -DTOP=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}
          "-DSOURCES=firmware/track/marq/quad_detector.cpp|firmware/track/marq/threshold.cpp|firmware/track/marq/contour.cpp|firmware/track/marq/quad_fit.cpp|firmware/track/marq/corner_refine.cpp|firmware/track/marq/marker_decode.cpp|firmware/track/marq/roi.cpp|firmware/track/marq/detector_scratch.cpp|firmware/track/marq/edge_refine.cpp|firmware/track/marq/template_matcher.cpp|firmware/track/pose/fixed_pose.cpp|firmware/track/luma/luma_convert.cpp|firmware/track/pose/undistortion_lookup.cpp"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/no_float_check.cmake)
set_tests_properties(lint_track_fixed_point_without_float PROPERTIES LABELS lint
  SKIP_REGULAR_EXPRESSION "skipped")
marq_add_test(test_pose_filter_timestamps SOURCES test_pose_filter_timestamps.cpp
  LIBS marq::track marq::synth marq::capture marq::app)
