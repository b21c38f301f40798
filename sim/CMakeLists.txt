# The sample-log generator (`livgo simulate`).
find_package(embree 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# The scenario presets, compiled in (see cmake/EmbedPresets.cmake).
file(GLOB LIVGO_SIM_PRESETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/sim/*.yaml
     ${PROJECT_SOURCE_DIR}/config/presets/*.yaml)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_presets.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/builtin_presets.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${LIVGO_SIM_PRESETS} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding simulator presets")

livgo_add_library(livgo_sim
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/builtin_presets.cpp
          camera_simulator.cpp gnss_constellation.cpp gnss_simulator.cpp gnss_stage.cpp
          imu_simulator.cpp jpeg.cpp lidar_simulator.cpp path_trajectory.cpp scenario_world.cpp
          simulation.cpp timeline.cpp world.cpp
  DEPS livgo_core livgo_geodesy livgo_rtklib livgo_rosmsg)
target_link_libraries(livgo_sim PRIVATE embree ${OpenCV_LIBS})
target_include_directories(livgo_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
