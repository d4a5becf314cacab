marq_add_room(track
  SOURCES tracker.cpp apriltag/apriltag_tracker.cpp pose/marker_pose.cpp
  PUBLIC_DEPS marq::base
  PRIVATE_DEPS Apriltag::apriltag)
