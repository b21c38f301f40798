# The filter: no file or network I/O, no PCL/ROS types (DESIGN.md "Estimator").
livgo_add_library(livgo_estimator
  SOURCES esikf/state.cpp esikf/imu_propagation.cpp esikf/iterated_update.cpp
          esikf/imu_initializer.cpp
          lidar/preprocess.cpp lidar/undistortion.cpp lidar/voxel_map.cpp
          lidar/point_to_plane.cpp lidar/degeneracy.cpp lidar/registration.cpp
          estimator.cpp
  DEPS livgo_core Threads::Threads)

# GNSS measurement models, integrity and single-point positioning. A target of its own: it
# needs the RTKLIB adapter (orbits, atmosphere) and geodesy, which the LiDAR-inertial core
# does not.
livgo_add_library(livgo_gnss
  SOURCES gnss/satellite_geometry.cpp gnss/measurement_models.cpp gnss/integrity.cpp gnss/spp.cpp
          gnss/gnss_filter.cpp gnss/gnss_solver.cpp
  DEPS livgo_core livgo_rtklib livgo_geodesy)
