# The service: unit tests of its parts, and integration tests against a real `livgo serve`
# process on loopback with the 20 s campus log of the pipeline tests' fixture.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
livgo_add_test(server_tests
  SOURCES server_test.cpp server_unit_test.cpp
  DEPS livgo_server PkgConfig::HTTPLIB
  PROPERTIES FIXTURES_REQUIRED campus_lio_log)
target_compile_definitions(server_tests PRIVATE LIVGO_LIO_LOG="${CMAKE_BINARY_DIR}/tests/pipeline/campus_lio_log")
add_dependencies(server_tests livgo)
