livgo_add_test(core_tests
  SOURCES time_test.cpp lie_test.cpp config_test.cpp types_test.cpp progress_test.cpp
          staged_folder_test.cpp
  DEPS livgo_core)
livgo_add_test(geodesy_tests SOURCES geodesy_test.cpp DEPS livgo_geodesy)
livgo_add_test(rtklib_tests
  SOURCES rtklib_adapter_test.cpp rtklib_models_test.cpp
  DEPS livgo_rtklib)
# The ephemeris evaluation against RTKLIB's satpos: simulator-made ephemerides, hand-made
# records and, when present, the shared real navigation files.
livgo_add_test(broadcast_orbit_tests SOURCES broadcast_orbit_test.cpp DEPS livgo_rtklib livgo_sim)
