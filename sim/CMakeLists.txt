# The sample-log generator (`livgo simulate`).
find_package(embree 3 REQUIRED)
livgo_add_library(livgo_sim
  SOURCES world.cpp lidar_simulator.cpp camera_simulator.cpp scenario_world.cpp
  DEPS livgo_core livgo_geodesy livgo_rtklib)
target_link_libraries(livgo_sim PRIVATE embree)
