livgo_add_test(rosmsg_tests SOURCES bag_writer_test.cpp DEPS livgo_rosmsg)

# md5sums and definition texts of rosmsg/*/*.h recomputed from the original .msg texts with
# Debian's genmsg (python3-genmsg lives in /usr/bin/python3's dist-packages).
add_test(NAME rosmsg_md5_check
         COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/md5_check.py
                 ${PROJECT_SOURCE_DIR}/rosmsg)
