marq_add_room(base
  SOURCES src/error.cpp src/log.cpp src/camera_model.cpp src/calibration.cpp
          src/marker_family.cpp src/command_line.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
