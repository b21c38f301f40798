# Ingest: bags written here by the BagWriter and by Debian's python3-rosbag, RINEX (shared real
# recordings, skipped when absent), UBX built byte by byte, the merged stream, bad input.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
livgo_add_test(ingest_tests
  SOURCES rosbag_source_test.cpp rinex_merged_test.cpp bad_input_test.cpp ubx_source_test.cpp
          ubx_sfrbx_test.cpp python_bag_test.cpp ros_wire_check_test.cpp rinex_line_check_test.cpp
  DEPS livgo_ingest)
# The tests encode JPEG/PNG images to put into bags.
target_link_libraries(ingest_tests PRIVATE ${OpenCV_LIBS})
target_include_directories(ingest_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# End to end on the livgo executable: `livgo inspect`, and the simulator's own logs read back.
livgo_add_test(ingest_cli_tests SOURCES inspect_cli_test.cpp DEPS livgo_ingest)
add_dependencies(ingest_cli_tests livgo)
