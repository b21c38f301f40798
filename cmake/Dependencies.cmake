# Debian 12 packages (installed by scripts/setup.sh). Imported targets from packaged config
# files are SYSTEM includes by default, which keeps project warnings readable.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# yaml-cpp 0.7's config exports a plain "yaml-cpp" target without include directories on some
# builds; give it a namespaced alias we can rely on.
if(NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp INTERFACE IMPORTED)
  target_link_libraries(yaml-cpp::yaml-cpp INTERFACE yaml-cpp)
  if(YAML_CPP_INCLUDE_DIR)
    target_include_directories(yaml-cpp::yaml-cpp SYSTEM INTERFACE ${YAML_CPP_INCLUDE_DIR})
  endif()
endif()

# RTKLIB: Debian ships libRTKLib.so; the header comes from the source package (setup.sh puts it
# in third_party/rtklib/include). The compile definitions must be exactly Debian's build flags:
# others change struct sizes and corrupt memory silently.
find_library(RTKLIB_LIBRARY NAMES RTKLib REQUIRED)
find_path(RTKLIB_INCLUDE_DIR rtklib.h PATHS ${PROJECT_SOURCE_DIR}/third_party/rtklib/include
          NO_DEFAULT_PATH)
if(NOT RTKLIB_INCLUDE_DIR)
  message(FATAL_ERROR "rtklib.h not found in third_party/rtklib/include: run scripts/setup.sh")
endif()
add_library(rtklib_debian INTERFACE IMPORTED)
target_include_directories(rtklib_debian SYSTEM INTERFACE ${RTKLIB_INCLUDE_DIR})
target_compile_definitions(rtklib_debian INTERFACE
  TRACE ENAGLO ENAGAL ENAQZS ENACMP ENAIRN NFREQ=5 NEXOBS=3)
target_link_libraries(rtklib_debian INTERFACE ${RTKLIB_LIBRARY} m)

# GeographicLib ships only a find module (in its own share folder).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

# ROS 1 bags (rosmsg/): Debian's librosbag-storage-dev (rosbag::Bag/View; librosbag itself,
# record/play, would pull roscpp) and roscpp_serialization. Their catkin configs need Debian's
# python3 (-DPython3_EXECUTABLE=/usr/bin/python3, as the Makefile passes). bag.h includes
# pluginlib, whose include folders come in rosbag_storage_INCLUDE_DIRS.
find_package(rosbag_storage REQUIRED)
find_package(roscpp_serialization REQUIRED)
add_library(ros1_bag_debian INTERFACE IMPORTED)
target_include_directories(ros1_bag_debian SYSTEM INTERFACE
  ${rosbag_storage_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS})
target_link_libraries(ros1_bag_debian INTERFACE
  ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES})
