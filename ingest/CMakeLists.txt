# Ingest: ROS1 bags (Debian's rosbag storage, through livgo_rosmsg's message types), RINEX and
# u-blox logs (through the RTKLIB adapter) as one time-ordered stream of core types, and the
# statistics behind `livgo inspect`. OpenCV decodes compressed images, PRIVATE: no OpenCV type
# leaves this library.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
livgo_add_library(livgo_ingest
  SOURCES checked_message_reader.cpp inspect.cpp merged_stream.cpp rinex_line_check.cpp
          rinex_source.cpp
          ros_conversions.cpp ros_wire_check.cpp
          rosbag_source.cpp
          sensor_message.cpp source_summary.cpp ubx_source.cpp
  DEPS livgo_core livgo_rtklib livgo_rosmsg)
target_link_libraries(livgo_ingest PRIVATE ${OpenCV_LIBS})
target_include_directories(livgo_ingest SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
