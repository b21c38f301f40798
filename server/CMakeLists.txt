# The mapping service (`livgo serve`): job store (SQLite), workers running the pipeline, the
# HTTP API (cpp-httplib) and the web UI's static files (built into BUILD/web by
# scripts/vendor_web.sh). httplib and libzip stay inside this folder's .cpp files.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
livgo_add_library(livgo_server
  SOURCES job.cpp job_store.cpp job_files.cpp job_log.cpp job_runner.cpp worker_pool.cpp
          http_api.cpp service.cpp
  DEPS livgo_pipeline nlohmann_json::nlohmann_json)
target_link_libraries(livgo_server PRIVATE PkgConfig::HTTPLIB PkgConfig::LIBZIP SQLite::SQLite3 yaml-cpp)
