livgo_add_test(esikf_tests SOURCES esikf_test.cpp rts_smoother_test.cpp DEPS livgo_estimator)
livgo_add_test(lidar_tests SOURCES voxel_map_test.cpp lidar_test.cpp flat_tables_test.cpp
  DEPS livgo_estimator)
livgo_add_test(gnss_tests SOURCES gnss_models_test.cpp gnss_spp_test.cpp
  DEPS livgo_gnss livgo_sim)
livgo_add_test(gnss_filter_tests SOURCES gnss_filter_test.cpp ionosphere_leveller_test.cpp DEPS livgo_gnss livgo_sim)
livgo_add_test(fusion_tests SOURCES time_calibration_test.cpp lever_arm_calibration_test.cpp enu_alignment_test.cpp bootstrap_smoother_test.cpp gnss_update_model_test.cpp
  DEPS livgo_estimator)
# NLOS scored per satellite on a simulated street canyon: a 120 s GNSS-only urban log (no LiDAR,
# no camera: two seconds to make), made once by ctest.
set(LIVGO_URBAN_GNSS_LOG ${CMAKE_CURRENT_BINARY_DIR}/urban_gnss_log)
add_test(NAME simulate.urban_gnss_log
         COMMAND livgo simulate --scenario urban --duration 120 --seed 1 --set scenario.camera=false
                 --set scenario.lidar=false --force -o ${LIVGO_URBAN_GNSS_LOG})
set_tests_properties(simulate.urban_gnss_log PROPERTIES FIXTURES_SETUP urban_gnss_log TIMEOUT 300)
livgo_add_test(gnss_nlos_tests SOURCES gnss_nlos_test.cpp DEPS livgo_gnss livgo_eval
               PROPERTIES FIXTURES_REQUIRED urban_gnss_log)
target_compile_definitions(gnss_nlos_tests PRIVATE LIVGO_URBAN_GNSS_LOG="${LIVGO_URBAN_GNSS_LOG}")
add_dependencies(gnss_nlos_tests livgo)
