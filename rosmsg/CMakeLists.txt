# ROS1 message types for bags in the M3DGR layout (header-only, in the form gencpp generates:
# rosmsg/<package>/<Type>.h, namespaces livox_ros_driver, livox_ros_driver2, gnss_comm) and the
# bag writer. Debian's librosbag-storage-dev / roscpp_serialization come in through the
# ros1_bag_debian target of cmake/Dependencies.cmake; PUBLIC, since the message headers include
# ros/serialization.h and std_msgs/Header.h.
if(NOT TARGET ros1_bag_debian)
  message(FATAL_ERROR "rosmsg/ needs the ros1_bag_debian target: add the ROS 1 bag block to "
                      "cmake/Dependencies.cmake")
endif()
livgo_add_library(livgo_rosmsg
  SOURCES bag_writer.cpp
  DEPS livgo_core ros1_bag_debian)
