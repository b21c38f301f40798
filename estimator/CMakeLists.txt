# GNSS measurement models, integrity, single-point positioning and the GNSS-only filter. A
# target of its own (RTKLIB adapter, geodesy) that `livgo gnss solve` uses without the
# LiDAR-inertial core; the core links it for the tightly coupled fusion (fusion/).
livgo_add_library(livgo_gnss
  SOURCES gnss/satellite_geometry.cpp gnss/measurement_models.cpp gnss/integrity.cpp gnss/spp.cpp
          gnss/gnss_filter.cpp gnss/gnss_solver.cpp gnss/ionosphere_leveller.cpp
  DEPS livgo_core livgo_rtklib livgo_geodesy)

# The filter: no file or network I/O, no PCL/ROS types (DESIGN.md "Estimator").
livgo_add_library(livgo_estimator
  SOURCES esikf/state.cpp esikf/imu_propagation.cpp esikf/iterated_update.cpp
          esikf/imu_initializer.cpp esikf/rts_smoother.cpp
          lidar/preprocess.cpp lidar/undistortion.cpp lidar/voxel_map.cpp
          lidar/point_to_plane.cpp lidar/degeneracy.cpp lidar/registration.cpp
          lidar/start_motion.cpp
          fusion/time_calibration.cpp fusion/enu_alignment.cpp fusion/gnss_update_model.cpp
          fusion/gnss_fusion.cpp fusion/bootstrap_smoother.cpp fusion/lever_arm_calibration.cpp
          estimator.cpp
  DEPS livgo_core livgo_gnss Threads::Threads)

