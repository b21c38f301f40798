# Fuzz targets for every parser. With -DLIVGO_FUZZ=ON (clang) each is a libFuzzer binary:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DLIVGO_FUZZ=ON
#   build-fuzz/fuzz/fuzz_config fuzz/corpus/config -max_total_time=60
# Otherwise each is built with a replay driver and ctest runs it over its seed corpus, so the
# targets keep compiling and the corpus (including past crashers) keeps passing.
function(livgo_add_fuzz_target name source)
  cmake_parse_arguments(ARG "" "CORPUS" "DEPS" ${ARGN})
  if(LIVGO_FUZZ)
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${source} replay_main.cpp)
    add_test(NAME fuzz.${name}.corpus
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${ARG_CORPUS})
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} livgo_warnings)
endfunction()

livgo_add_fuzz_target(fuzz_config config_fuzz.cpp CORPUS config DEPS livgo_core)
livgo_add_fuzz_target(fuzz_rinex rinex_fuzz.cpp CORPUS rinex DEPS livgo_rtklib)
include(${CMAKE_CURRENT_SOURCE_DIR}/ingest_fuzz_targets.cmake)
livgo_add_fuzz_target(fuzz_server server_fuzz.cpp CORPUS server DEPS livgo_server)
