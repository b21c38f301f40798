livgo_add_test(sim_tests
  SOURCES world_lidar_test.cpp camera_test.cpp
  DEPS livgo_sim)
