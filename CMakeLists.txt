cmake_minimum_required(VERSION 3.22)
project(livgo VERSION 0.1.0 LANGUAGES C CXX)

# Release with debug info unless the user asks otherwise: fast enough to map real logs and
# still debuggable.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LIVGO_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(LIVGO_BUILD_TESTS "Build the unit and integration tests" ON)
option(LIVGO_BUILD_BENCH "Build the benchmarks" ON)
option(LIVGO_FUZZ "Build the fuzz targets as libFuzzer binaries (clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/LivgoOptions.cmake)
include(cmake/Dependencies.cmake)

# Where tests look for the shared real-data folder (absent data makes those tests skip).
set(LIVGO_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared real GNSS/LiDAR recordings")

add_subdirectory(core)
add_subdirectory(rosmsg)
add_subdirectory(ingest)
add_subdirectory(estimator)
add_subdirectory(pipeline)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(server)
add_subdirectory(app)

if(LIVGO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LIVGO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)
