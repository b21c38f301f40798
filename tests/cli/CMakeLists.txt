# End-to-end checks of the livgo executable: exit codes and the messages a user sees.
livgo_add_test(cli_tests SOURCES cli_test.cpp gnss_solve_cli_test.cpp DEPS livgo_core)
add_dependencies(cli_tests livgo)
