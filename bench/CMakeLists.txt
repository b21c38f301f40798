find_package(benchmark REQUIRED)
add_executable(livgo_bench_core core_bench.cpp)
target_link_libraries(livgo_bench_core PRIVATE livgo_core livgo_warnings benchmark::benchmark
                      benchmark::benchmark_main)

add_executable(livgo_bench_ingest_stream ingest_stream.cpp)
target_link_libraries(livgo_bench_ingest_stream PRIVATE livgo_ingest livgo_warnings)

add_executable(livgo_bench_gnss gnss_bench.cpp)
target_link_libraries(livgo_bench_gnss PRIVATE livgo_gnss livgo_warnings benchmark::benchmark
                      benchmark::benchmark_main)
target_include_directories(livgo_bench_gnss PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(livgo_bench_gnss PRIVATE LIVGO_SHARED_DATA_DIR="${LIVGO_SHARED_DATA_DIR}")
