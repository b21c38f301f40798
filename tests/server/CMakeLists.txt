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

# The web UI in a real browser (Debian's chromium through playwright-core, both installed by
# scripts/setup.sh and scripts/vendor_web.sh): upload through the page, wait for completion,
# view map.ply. Exits 77 (skipped) when node, chromium or the vendored files are missing.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME WebUi.UploadThroughThePageAndViewTheMap
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/web_ui.test.mjs)
  set_tests_properties(WebUi.UploadThroughThePageAndViewTheMap PROPERTIES
    ENVIRONMENT "LIVGO_BIN=${CMAKE_BINARY_DIR}/livgo;LIVGO_WEB_DIR=${CMAKE_BINARY_DIR}/web;LIVGO_WEB_DEPS=${CMAKE_BINARY_DIR}/web-deps;LIVGO_TEST_LOG=${CMAKE_BINARY_DIR}/tests/pipeline/campus_lio_log"
    SKIP_RETURN_CODE 77 FIXTURES_REQUIRED campus_lio_log TIMEOUT 400)
endif()
