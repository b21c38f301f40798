# End-to-end LIO: a 20 s simulated campus log made once by ctest, shared by these tests.
set(LIVGO_LIO_LOG ${CMAKE_CURRENT_BINARY_DIR}/campus_lio_log)
add_test(NAME simulate.campus_lio_log
         COMMAND livgo simulate --scenario campus --duration 20 --seed 3 --force -o ${LIVGO_LIO_LOG})
set_tests_properties(simulate.campus_lio_log PROPERTIES FIXTURES_SETUP "campus_lio_log;pipeline_logs"
                     TIMEOUT 300)
# The same walk with a GNSS clock 0.6 s ahead of the recorder (more than gnss.max_latency_s).
set(LIVGO_OFFSET_LOG ${CMAKE_CURRENT_BINARY_DIR}/campus_offset_log)
add_test(NAME simulate.campus_offset_log
         COMMAND livgo simulate --scenario campus --duration 20 --seed 3
                 --set scenario.gnss_time_offset_s=0.6 --force -o ${LIVGO_OFFSET_LOG})
set_tests_properties(simulate.campus_offset_log PROPERTIES FIXTURES_SETUP pipeline_logs TIMEOUT 300)
livgo_add_test(pipeline_tests
  SOURCES map_pipeline_test.cpp estimator_robustness_test.cpp lidar_register_test.cpp
  DEPS livgo_pipeline livgo_eval livgo_eval_suite livgo_ingest
  # One fixture with both logs as setups: a list here would reach gtest_discover_tests split
  # into words, and the second log's name became a property of its own (the offset test then
  # ran before its log existed and skipped, silently, on a fresh clone).
  PROPERTIES FIXTURES_REQUIRED pipeline_logs)
target_compile_definitions(pipeline_tests PRIVATE LIVGO_LIO_LOG="${LIVGO_LIO_LOG}"
                           LIVGO_OFFSET_LOG="${LIVGO_OFFSET_LOG}")
add_dependencies(pipeline_tests livgo)

# The real scan pair against PCL's registration (an independent solver); PCL's registration
# headers only here.
find_package(PCL 1.13 REQUIRED COMPONENTS common io registration features filters search kdtree)
livgo_add_test(scan_pair_crosscheck_tests
  SOURCES scan_pair_crosscheck_test.cpp
  DEPS livgo_pipeline ${PCL_LIBRARIES})
target_include_directories(scan_pair_crosscheck_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# A flight that starts at cruise: a 70 s simulated UAV log, mapped from 20 s in (20 m/s, level:
# the IMU calls it static, the scans over the ground cannot tell; lidar/start_motion.hpp).
set(LIVGO_UAV_LOG ${CMAKE_CURRENT_BINARY_DIR}/uav_cruise_log)
add_test(NAME simulate.uav_cruise_log
         COMMAND livgo simulate --scenario uav --duration 70 --seed 1 --set scenario.camera=false
                 --force -o ${LIVGO_UAV_LOG})
set_tests_properties(simulate.uav_cruise_log PROPERTIES FIXTURES_SETUP uav_cruise_log TIMEOUT 300)
livgo_add_test(cruise_start_tests
  SOURCES cruise_start_test.cpp
  DEPS livgo_pipeline livgo_eval livgo_eval_suite
  PROPERTIES FIXTURES_REQUIRED uav_cruise_log)
target_compile_definitions(cruise_start_tests PRIVATE LIVGO_UAV_LOG="${LIVGO_UAV_LOG}")
add_dependencies(cruise_start_tests livgo)
