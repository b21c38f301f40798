# Trajectory evaluation (`livgo eval`): TUM I/O, association, Umeyama alignment, ATE/RPE.
find_package(nlohmann_json 3 REQUIRED)
livgo_add_library(livgo_eval
  SOURCES tum_io.cpp association.cpp alignment.cpp metrics.cpp report.cpp
  DEPS livgo_core livgo_geodesy)
target_link_libraries(livgo_eval PUBLIC nlohmann_json::nlohmann_json)

# The scenario suite runs the simulator: its own target so livgo_eval stays free of sim/.
# It also runs livgo's own pipeline for the estimator rows.
livgo_add_library(livgo_eval_suite SOURCES suite.cpp suite_lio.cpp
  DEPS livgo_eval livgo_sim livgo_geodesy livgo_pipeline)
