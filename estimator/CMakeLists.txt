# The filter: no file or network I/O, no PCL/ROS types (DESIGN.md "Estimator").
livgo_add_library(livgo_estimator
  SOURCES esikf/state.cpp esikf/imu_propagation.cpp esikf/iterated_update.cpp
          esikf/imu_initializer.cpp
          lidar/preprocess.cpp lidar/undistortion.cpp lidar/voxel_map.cpp
          lidar/point_to_plane.cpp lidar/degeneracy.cpp lidar/registration.cpp
          estimator.cpp
  DEPS livgo_core Threads::Threads)
