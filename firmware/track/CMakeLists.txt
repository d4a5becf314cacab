marq_add_room(track
  SOURCES tracker.cpp tracker_config.cpp apriltag/apriltag_tracker.cpp pose/marker_pose.cpp
          pose/square_pose.cpp pose/point_pose.cpp pose/fixed_pose.cpp
          marq/marq_tracker.cpp marq/quad_detector.cpp marq/detector_scratch.cpp marq/threshold.cpp
          marq/contour.cpp marq/quad_fit.cpp marq/corner_refine.cpp marq/marker_decode.cpp marq/roi.cpp
          marq/edge_refine.cpp marq/code_table.cpp
          marq/template_matcher.cpp marq/template_pattern.cpp
          board/board.cpp board/board_yaml.cpp filter/one_euro.cpp filter/pose_layer.cpp luma/luma_convert.cpp
          pose/undistortion_map.cpp pose/undistortion_lookup.cpp
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS Apriltag::apriltag yaml-cpp)
# The detector's per-pixel loops (tile minimum / maximum) are written for the
# vectorizer, which -O2's cost model leaves off; the stages split out of
# quad_detector.cpp keep the options they were tuned with. GCC's options:
# clang (the fuzz tree) vectorizes at -O2 already and knows no cost model flag.
set_source_files_properties(marq/quad_detector.cpp marq/threshold.cpp marq/contour.cpp
  marq/quad_fit.cpp marq/corner_refine.cpp marq/marker_decode.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<AND:$<NOT:$<CONFIG:Debug>>,$<CXX_COMPILER_ID:GNU>>:-ftree-vectorize;-fvect-cost-model=dynamic>")
