# Whole runs: ingest -> estimator -> outputs (`livgo map`), and the point-cloud file I/O of the
# LiDAR tools. PCL stays inside point_cloud_io.cpp.
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(nlohmann_json 3 REQUIRED)
livgo_add_library(livgo_pipeline
  SOURCES map_pipeline.cpp map_accumulator.cpp bootstrap_span.cpp batch_ionosphere.cpp run_smoothing.cpp point_cloud_io.cpp trajectory_export.cpp
  DEPS livgo_estimator livgo_ingest livgo_eval nlohmann_json::nlohmann_json)
target_include_directories(livgo_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(livgo_pipeline PRIVATE ${PCL_LIBRARIES})
