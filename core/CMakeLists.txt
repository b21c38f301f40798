livgo_add_library(livgo_core
  SOURCES config.cpp gnss.cpp image.cpp lidar.cpp logging.cpp progress.cpp rig.cpp staged_folder.cpp
          state.cpp time.cpp
          lie.cpp
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog)

add_subdirectory(rtklib)
add_subdirectory(geodesy)
