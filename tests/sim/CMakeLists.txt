livgo_add_test(sim_tests
  SOURCES world_lidar_test.cpp camera_test.cpp trajectory_test.cpp imu_simulator_test.cpp
          gnss_simulator_test.cpp
  DEPS livgo_sim)
# One short campus log, made once by ctest and shared by the end-to-end tests that read it.
set(LIVGO_CAMPUS_LOG ${CMAKE_CURRENT_BINARY_DIR}/campus_log)
add_test(NAME simulate.campus_log
         COMMAND livgo simulate --scenario campus --duration 6 --seed 5 --force -o ${LIVGO_CAMPUS_LOG})
set_tests_properties(simulate.campus_log PROPERTIES FIXTURES_SETUP campus_log TIMEOUT 300)
livgo_add_test(simulate_tests SOURCES simulate_test.cpp timeline_test.cpp DEPS livgo_rtklib livgo_geodesy
               PROPERTIES FIXTURES_REQUIRED campus_log)
target_compile_definitions(simulate_tests PRIVATE LIVGO_CAMPUS_LOG="${LIVGO_CAMPUS_LOG}")
add_dependencies(simulate_tests livgo)
