# Fuzz targets of ingest/ (included from fuzz/CMakeLists.txt): the RINEX and UBX sources, and
# the CustomMsg / PointCloud2 conversions, serialized ROS messages through the wire check and
# roscpp. Seeds under fuzz/corpus/<name>/.
livgo_add_fuzz_target(fuzz_ingest_rinex ingest_rinex_fuzz.cpp CORPUS ingest_rinex
                      DEPS livgo_ingest)
livgo_add_fuzz_target(fuzz_ingest_ubx ingest_ubx_fuzz.cpp CORPUS ingest_ubx DEPS livgo_ingest)
livgo_add_fuzz_target(fuzz_ingest_custommsg ingest_custommsg_fuzz.cpp CORPUS ingest_custommsg
                      DEPS livgo_ingest)
livgo_add_fuzz_target(fuzz_ingest_pointcloud2 ingest_pointcloud2_fuzz.cpp
                      CORPUS ingest_pointcloud2 DEPS livgo_ingest)
livgo_add_fuzz_target(fuzz_ingest_rosmsg ingest_rosmsg_fuzz.cpp CORPUS ingest_rosmsg
                      DEPS livgo_ingest)
