# Geodesy (GeographicLib) as its own small target so core stays Eigen + yaml-cpp only.
livgo_add_library(livgo_geodesy SOURCES enu_frame.cpp DEPS livgo_core ${GeographicLib_LIBRARIES})
target_include_directories(livgo_geodesy SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
