find_package(GTest REQUIRED)
include(GoogleTest)

# livgo_add_test(NAME SOURCES... DEPS... [PROPERTIES k v ...]): one GoogleTest executable,
# its cases registered with ctest one by one (each case runs in its own process). Tests find
# the shared real data through LIVGO_SHARED_DATA_DIR.
function(livgo_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} livgo_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    LIVGO_SHARED_DATA_DIR="${LIVGO_SHARED_DATA_DIR}"
    LIVGO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LIVGO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${ARG_PROPERTIES})
endfunction()

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(rosmsg)
add_subdirectory(ingest)
add_subdirectory(sim)
add_subdirectory(estimator)
add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(server)
