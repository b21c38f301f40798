# Trajectory evaluation: metric unit tests, and the `livgo eval` end-to-end test.
livgo_add_test(eval_tests
  SOURCES tum_io_test.cpp association_test.cpp alignment_test.cpp metrics_test.cpp report_test.cpp
  DEPS livgo_eval)
livgo_add_test(eval_cli_tests SOURCES eval_cli_test.cpp DEPS livgo_eval)
add_dependencies(eval_cli_tests livgo)
include(${CMAKE_CURRENT_LIST_DIR}/suite.cmake)
