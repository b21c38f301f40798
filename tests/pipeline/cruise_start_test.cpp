// A log that starts in flight: the fixed wing cruises level at 20 m/s, which the IMU cannot
// tell from standing still, and the first scans over gentle ground hold the position too
// weakly to measure the motion (lidar/start_motion.hpp). The first GNSS velocity gives the
// start's speed along the forward axis, the velocity change GNSS sees over the next seconds
// the start's tilt, and the run georeferences as one that started on the ground.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "eval/metrics.hpp"
#include "eval/suite.hpp"
#include "eval/tum_io.hpp"
#include "pipeline/map_pipeline.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;

const std::string kLog = LIVGO_UAV_LOG;

struct CruiseRun {
  pipeline::MapSummary summary;
  double enu_rmse_m = 0.0;
  double time_offset_s = 0.0;
};

CruiseRun map_from_cruise(bool gnss_speed, const std::string& name) {
  auto options = pipeline::load_map_options(kLog + "/livgo.yaml");
  options.estimator.gnss.enable = true;
  options.estimator.start_motion.gnss_speed = gnss_speed;
  const fs::path out = fs::temp_directory_path() / "livgo_cruise_start_test" / name;
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  pipeline::MapRequest request;
  request.bag_path = kLog + "/log.bag";
  request.output_dir = out.string();
  request.skip_s = 20.0;
  Progress progress;
  CancelToken cancel;
  CruiseRun run;
  run.summary = pipeline::run_map(request, options, progress, cancel);
  if (!run.summary.georeferenced) return run;
  const eval::LogTruth truth = eval::read_log_truth(kLog);
  eval::EvalOptions eo;
  eo.align = eval::AlignMode::none;
  run.enu_rmse_m =
      eval::evaluate(truth.gt, eval::read_tum((out / "trajectory_enu.tum").string()), eo)
          .ate_translation_m.rmse;
  run.time_offset_s =
      nlohmann::json::parse(std::ifstream(out / "georef.json"))["time_offset_s"].get<double>();
  return run;
}

bool has_event(const pipeline::MapSummary& s, const std::string& what) {
  return std::any_of(s.events.begin(), s.events.end(),
                     [&](const std::string& e) { return e.find(what) != std::string::npos; });
}

TEST(CruiseStart, TheGnssVelocityStartsAFlightAtCruise) {
  if (!fs::exists(kLog + "/log.bag")) {
    GTEST_SKIP() << kLog << " missing: run through ctest (fixture simulate.uav_cruise_log)";
  }
  const eval::LogTruth truth = eval::read_log_truth(kLog);
  const CruiseRun run = map_from_cruise(true, "gnss_speed");
  EXPECT_TRUE(has_event(run.summary, "moving start from GNSS"));
  EXPECT_TRUE(has_event(run.summary, "start tilt from GNSS"));
  ASSERT_TRUE(run.summary.georeferenced) << run.summary.gnss_status;
  std::cout << "UAV from cruise: ENU 3D RMSE " << run.enu_rmse_m << " m, time offset "
            << run.time_offset_s << " s (truth " << truth.gnss_time_offset_s << ")\n";
  // Measured 0.52 m (most of it the first two seconds, before the tilt is known) and 0.120 s.
  EXPECT_LT(run.enu_rmse_m, 1.0);
  EXPECT_NEAR(run.time_offset_s, truth.gnss_time_offset_s, 0.02);

  // Without it the odometry starts at 0 m/s and the speeds never match the GNSS's.
  const CruiseRun standing = map_from_cruise(false, "standing");
  EXPECT_FALSE(has_event(standing.summary, "moving start from GNSS"));
  EXPECT_TRUE(!standing.summary.georeferenced || standing.enu_rmse_m > 5.0)
      << standing.enu_rmse_m;
}

}  // namespace
}  // namespace livgo
