# End-to-end LIO: a 20 s simulated campus log made once by ctest, shared by these tests.
set(LIVGO_LIO_LOG ${CMAKE_CURRENT_BINARY_DIR}/campus_lio_log)
add_test(NAME simulate.campus_lio_log
         COMMAND livgo simulate --scenario campus --duration 20 --seed 3 --force -o ${LIVGO_LIO_LOG})
set_tests_properties(simulate.campus_lio_log PROPERTIES FIXTURES_SETUP campus_lio_log TIMEOUT 300)
livgo_add_test(pipeline_tests
  SOURCES map_pipeline_test.cpp estimator_robustness_test.cpp lidar_register_test.cpp
  DEPS livgo_pipeline livgo_eval livgo_eval_suite livgo_ingest
  PROPERTIES FIXTURES_REQUIRED campus_lio_log)
target_compile_definitions(pipeline_tests PRIVATE LIVGO_LIO_LOG="${LIVGO_LIO_LOG}")
add_dependencies(pipeline_tests livgo)
