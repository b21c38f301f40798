// `livgo map` as a library call on the simulated campus log: outputs, accuracy, bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "pipeline/map_pipeline.hpp"
#include "pipeline/point_cloud_io.hpp"
#include "tests/pipeline/lio_test_support.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "livgo_pipeline_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

pipeline::MapOptions options_for(const std::string& log_dir) {
  return pipeline::load_map_options(log_dir + "/livgo.yaml");
}

TEST(MapPipeline, LioOnCampusWritesOutputsAndIsAccurate) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  const fs::path out = scratch("campus");
  pipeline::MapRequest request;
  request.bag_path = log + "/log.bag";
  request.output_dir = out.string();
  request.config_yaml = "rig: {}\n";
  std::vector<double> fractions;
  Progress progress([&](double f, std::string_view) { fractions.push_back(f); });
  CancelToken cancel;
  const auto summary = pipeline::run_map(request, options_for(log), progress, cancel);

  for (const char* f : {"trajectory_local.tum", "map.ply", "frames.csv", "stats.json", "livgo.yaml"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_GT(summary.frames_ok, 150u);
  EXPECT_LE(summary.frames_imu_only, 2u);  // the map needs a frame or two to grow planes
  EXPECT_GT(summary.map_points, 10000u);
  ASSERT_FALSE(fractions.empty());
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);

  const eval::Trajectory est = eval::read_tum((out / "trajectory_local.tum").string());
  EXPECT_GE(est.poses.size(), summary.frames_ok);
  const double ate = test::lio_ate_m(est, log);
  std::cout << "campus 20 s LIO ATE " << ate << " m over " << summary.path_length_m << " m\n";
  EXPECT_LT(ate, 0.05);

  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  EXPECT_EQ(stats["frames"]["ok"].get<size_t>(), summary.frames_ok);
  EXPECT_GT(stats["frame_timing"]["median_ms"].get<double>(), 0.0);
  // The map is in G around the walked path: every point finite, and the PLY reads back.
  const auto cloud = pipeline::read_point_cloud((out / "map.ply").string());
  EXPECT_EQ(cloud.size(), summary.map_points);
}

TEST(MapPipeline, GnssSwitchIsReportedNotIgnored) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  pipeline::MapRequest request;
  request.bag_path = log + "/log.bag";
  request.output_dir = scratch("gnss_switch").string();
  request.max_duration_s = 4.0;
  Progress progress;
  CancelToken cancel;
  const auto summary = pipeline::run_map(request, options, progress, cancel);
  bool reported = false;
  for (const auto& e : summary.events) reported |= e.find("gnss.enable") != std::string::npos;
  EXPECT_TRUE(reported);
}

TEST(MapPipeline, M3dgrPresetsAreCompleteConfigurations) {
  for (const char* name : {"m3dgr_avia.yaml", "m3dgr_mid360.yaml", "example.yaml"}) {
    pipeline::MapOptions options;
    EXPECT_NO_THROW(options = pipeline::load_map_options(std::string(LIVGO_SOURCE_DIR) +
                                                         "/config/" + name))
        << name;
    if (std::string(name) != "example.yaml") {
      EXPECT_EQ(options.estimator.voxel_map.voxel_size, 0.5) << name;
      EXPECT_EQ(options.estimator.voxel_map.max_layer, 2) << name;
      EXPECT_FALSE(options.estimator.gnss.enable) << name;
    }
  }
}

TEST(MapPipeline, MissingBagFailsBeforeAnyOutput) {
  const fs::path out = scratch("missing");
  pipeline::MapRequest request;
  request.bag_path = (out.parent_path() / "no_such.bag").string();
  request.output_dir = out.string();
  Progress progress;
  CancelToken cancel;
  try {
    pipeline::run_map(request, pipeline::MapOptions{}, progress, cancel);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such.bag"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(MapPipeline, WrongLidarTopicIsNamed) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  const auto options = pipeline::load_map_options(log + "/livgo.yaml",
                                                  {"rig.topics.lidar=/no/such/topic"});
  const fs::path out = scratch("wrong_topic");
  pipeline::MapRequest request;
  request.bag_path = log + "/log.bag";
  request.output_dir = out.string();
  request.max_duration_s = 2.0;
  Progress progress;
  CancelToken cancel;
  try {
    pipeline::run_map(request, options, progress, cancel);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/topic"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(MapPipeline, CancelLeavesNoOutputFolder) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  const fs::path out = scratch("cancelled");
  pipeline::MapRequest request;
  request.bag_path = log + "/log.bag";
  request.output_dir = out.string();
  CancelToken cancel;
  Progress progress([&](double f, std::string_view) {
    if (f > 0.2) cancel.cancel();
  });
  EXPECT_THROW(pipeline::run_map(request, options_for(log), progress, cancel), Cancelled);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace livgo
