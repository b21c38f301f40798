# The livgo executable: the composition root. Commands come from the modules that own them.
find_package(CLI11 REQUIRED)
add_library(livgo_cli STATIC cli.cpp config_command.cpp program_options.cpp
            ${PROJECT_SOURCE_DIR}/core/cli/time_command.cpp
            ${PROJECT_SOURCE_DIR}/core/rtklib/cli/gnss_summary_command.cpp
            ${PROJECT_SOURCE_DIR}/estimator/gnss/cli/gnss_solve_command.cpp
            ${PROJECT_SOURCE_DIR}/sim/cli/simulate_command.cpp
            ${PROJECT_SOURCE_DIR}/eval/cli/eval_command.cpp
            ${PROJECT_SOURCE_DIR}/eval/cli/eval_suite_command.cpp
            ${PROJECT_SOURCE_DIR}/ingest/cli/inspect_command.cpp
            ${PROJECT_SOURCE_DIR}/pipeline/cli/map_command.cpp
            ${PROJECT_SOURCE_DIR}/pipeline/cli/lidar_register_command.cpp
            ${PROJECT_SOURCE_DIR}/server/cli/serve_command.cpp)
target_include_directories(livgo_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(livgo_cli PRIVATE livgo_warnings PUBLIC livgo_core livgo_rtklib livgo_ingest livgo_sim livgo_eval livgo_eval_suite livgo_pipeline livgo_gnss livgo_server CLI11::CLI11)

# The service's defaults: the web UI built into the build tree, presets from the source tree.
set_source_files_properties(${PROJECT_SOURCE_DIR}/server/cli/serve_command.cpp PROPERTIES COMPILE_DEFINITIONS
  "LIVGO_VERSION=\"${PROJECT_VERSION}\";LIVGO_DEFAULT_WEB_DIR=\"${CMAKE_BINARY_DIR}/web\";LIVGO_DEFAULT_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/config\"")
add_executable(livgo main.cpp)
target_link_libraries(livgo PRIVATE livgo_cli livgo_warnings)
target_compile_definitions(livgo PRIVATE LIVGO_VERSION="${PROJECT_VERSION}")
# build/livgo, where the README and the Makefile say it is.
set_target_properties(livgo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
