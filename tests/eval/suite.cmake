# `livgo eval suite` tests. Include from tests/eval/CMakeLists.txt:
#   include(${CMAKE_CURRENT_LIST_DIR}/suite.cmake)
# Needs the livgo_eval_suite library (eval/CMakeLists.txt) and eval_suite_command.cpp in
# livgo_cli (app/CMakeLists.txt). The suite run simulates 20 s of the open scenario without
# camera and LiDAR (about 1-2 s per test process); plots are checked when /usr/bin/python3 has
# matplotlib, the rtklib_spp figures when /usr/bin/rnx2rtkp exists.
livgo_add_test(eval_suite_tests SOURCES suite_test.cpp DEPS livgo_cli livgo_eval_suite)
add_dependencies(eval_suite_tests livgo)
# The campus degeneracy figures on a 75 s walk (about 15 s: LiDAR simulated, no camera).
livgo_add_test(lio_degeneracy_tests SOURCES lio_degeneracy_test.cpp DEPS livgo_eval_suite)
add_dependencies(lio_degeneracy_tests livgo)
