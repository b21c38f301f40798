find_package(benchmark REQUIRED)
add_executable(livgo_bench_core core_bench.cpp)
target_link_libraries(livgo_bench_core PRIVATE livgo_core livgo_warnings benchmark::benchmark
                      benchmark::benchmark_main)

add_executable(livgo_bench_ingest_stream ingest_stream.cpp)
target_link_libraries(livgo_bench_ingest_stream PRIVATE livgo_ingest livgo_warnings)
