marq_add_room(track
  SOURCES tracker.cpp apriltag/apriltag_tracker.cpp pose/marker_pose.cpp
          pose/square_pose.cpp pose/fixed_pose.cpp
          marq/marq_tracker.cpp marq/quad_detector.cpp marq/code_table.cpp
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS Apriltag::apriltag)
