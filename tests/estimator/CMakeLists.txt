livgo_add_test(esikf_tests SOURCES esikf_test.cpp DEPS livgo_estimator)
livgo_add_test(lidar_tests SOURCES voxel_map_test.cpp lidar_test.cpp DEPS livgo_estimator)
livgo_add_test(gnss_tests SOURCES gnss_models_test.cpp gnss_spp_test.cpp
  DEPS livgo_gnss livgo_sim)
livgo_add_test(gnss_filter_tests SOURCES gnss_filter_test.cpp DEPS livgo_gnss livgo_sim)
livgo_add_test(fusion_tests SOURCES time_calibration_test.cpp enu_alignment_test.cpp gnss_update_model_test.cpp
  DEPS livgo_estimator)
