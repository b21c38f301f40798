// `livgo map` as a library call on the simulated campus log: outputs, accuracy, bad input.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "eval/tum_io.hpp"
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

// `livgo map` on the 20 s campus log into `out` (optionally its first `duration_s`, from
// `skip_s` in).
pipeline::MapSummary map_campus_log(const pipeline::MapOptions& options, const fs::path& out,
                                    std::optional<double> duration_s = std::nullopt,
                                    std::optional<double> skip_s = std::nullopt) {
  pipeline::MapRequest request;
  request.bag_path = test::lio_log_dir() + "/log.bag";
  request.output_dir = out.string();
  request.max_duration_s = duration_s;
  request.skip_s = skip_s;
  Progress progress;
  CancelToken cancel;
  return pipeline::run_map(request, options, progress, cancel);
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

  for (const char* f : {"trajectory_local.tum", "map.ply", "frames.csv", "stats.json", "livgo.yaml", "run.log"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  {
    // Each point carries the GPS time of its scan, inside the log's span.
    std::ifstream ply(out / "map.ply", std::ios::binary);
    std::string header, line;
    size_t vertices = 0;
    while (std::getline(ply, line) && line != "end_header") {
      header += line + "\n";
      if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
    }
    EXPECT_NE(header.find("property double gps_time"), std::string::npos) << header;
    ASSERT_GT(vertices, 1000u);
    struct Row {
      float x, y, z, intensity;
      double t;
    };
    static_assert(sizeof(Row) == 24);
    std::vector<Row> rows(vertices);
    ply.read(reinterpret_cast<char*>(rows.data()), static_cast<std::streamsize>(vertices * sizeof(Row)));
    ASSERT_TRUE(ply);
    const auto traj = eval::read_tum((out / "trajectory_local.tum").string());
    const double t0 = traj.poses.front().time.seconds(), t1 = traj.poses.back().time.seconds();
    EXPECT_GE(rows.front().t, t0 - 1e-6);
    EXPECT_LE(rows.back().t, t1 + 1e-6);
    EXPECT_GT(rows.back().t - rows.front().t, 10.0);
  }
  {
    // frames.csv: the velocity, gravity and accelerometer bias sigma in G per frame (for
    // finding where a run drifted), read by column name.
    std::ifstream csv(out / "frames.csv");
    std::string header, line, last;
    std::getline(csv, header);
    while (std::getline(csv, line)) last = line;
    auto split = [](const std::string& text) {  // the reason column is quoted
      std::vector<std::string> fields(1);
      bool quoted = false;
      for (const char c : text) {
        if (c == '"') quoted = !quoted;
        if (c == ',' && !quoted) fields.emplace_back();
        else fields.back() += c;
      }
      return fields;
    };
    const std::vector<std::string> names = split(header), values = split(last);
    ASSERT_EQ(names.size(), values.size()) << header << "\n" << last;
    auto column = [&](const std::string& name) {
      const auto it = std::find(names.begin(), names.end(), name);
      EXPECT_NE(it, names.end()) << name << " not in " << header;
      return it == names.end() ? std::nan("")
                               : std::atof(values[static_cast<size_t>(it - names.begin())].c_str());
    };
    const double speed = column("speed_mps");
    EXPECT_NEAR(std::hypot(column("velocity_x"), column("velocity_y"), column("velocity_z")), speed,
                1e-5) << last;
    EXPECT_NEAR(std::hypot(column("gravity_x"), column("gravity_y"), column("gravity_z")), 9.81,
                1e-3) << last;
    for (const char* axis : {"x", "y", "z"}) {
      const double sigma = column(std::string("accel_bias_sigma_") + axis);
      EXPECT_GT(sigma, 0.0) << last;
      EXPECT_LT(sigma, 0.1) << last;  // the prior is 0.01 m/s^2 and the bias only walks from it
    }
  }
  const std::string run_log = [&] {
    std::ifstream in(out / "run.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(run_log.find("initialised"), std::string::npos) << run_log;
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

// --skip: the run starts 8 s into the log, the first 8 s of sensor data are not read;
// --duration still counts from the log's start. The walker is moving then (1.4 m/s): the first
// two scans give the velocity (lidar/start_motion.hpp); without that check the odometry started
// at rest and lost 6 m (ATE 2.8 m).
TEST(MapPipeline, SkipStartsTheRunLaterOnAMovingStart) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto run = [&](const char* name, std::optional<double> skip, bool check_start) {
    auto options = options_for(log);
    options.estimator.start_motion.enable = check_start;
    const fs::path out = scratch(name);
    const auto summary = map_campus_log(options, out, 16.0, skip);
    return std::make_pair(eval::read_tum((out / "trajectory_local.tum").string()), summary);
  };
  const auto [whole, whole_summary] = run("skip_none", std::nullopt, true);
  const auto [late, late_summary] = run("skip_8", 8.0, true);
  ASSERT_FALSE(whole.poses.empty());
  ASSERT_FALSE(late.poses.empty());
  const double first = whole.poses.front().time.seconds();
  EXPECT_GE(late.poses.front().time.seconds() - first, 7.8);
  EXPECT_NEAR(late.poses.back().time.seconds(), whole.poses.back().time.seconds(), 0.2);
  EXPECT_LT(late.poses.size(), whole.poses.size() * 3 / 4);
  const bool moving_start = std::any_of(late_summary.events.begin(), late_summary.events.end(),
                                        [](const std::string& e) { return e.find("moving start:") != std::string::npos; });
  EXPECT_TRUE(moving_start);
  const double ate = test::lio_ate_m(late, log);
  std::cout << "campus from 8 s, LIO ATE " << ate << " m\n";
  EXPECT_LT(ate, 0.3);
  const auto unchecked = run("skip_8_unchecked", 8.0, false).first;
  EXPECT_GT(test::lio_ate_m(unchecked, log), 1.0);
}

TEST(MapPipeline, SkipPastTheEndIsNamed) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  const fs::path out = scratch("skip_past_end");
  try {
    map_campus_log(options_for(log), out, std::nullopt, 100.0);  // the log is 20 s
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("past the log's end"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

// The fusion end to end on the 20 s campus log: DTW and the alignment start the GNSS updates
// once the walker has covered enough ground, and the outputs are georeferenced.
TEST(MapPipeline, GnssFusionGeoreferencesTheRun) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  const fs::path out = scratch("gnss_fusion");
  const auto summary = map_campus_log(options, out);
  ASSERT_TRUE(summary.georeferenced) << summary.gnss_status;
  EXPECT_GT(summary.gnss_epochs_fused, 20u);
  for (const char* f : {"trajectory_enu.tum", "trajectory.kml", "trajectory.geojson",
                        "georef.json", "gnss.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const eval::LogTruth truth = eval::read_log_truth(log);
  const auto georef = nlohmann::json::parse(std::ifstream(out / "georef.json"));
  const double offset = georef["time_offset_s"].get<double>();
  std::cout << "campus 20 s: GNSS time offset " << offset << " s (truth "
            << truth.gnss_time_offset_s << ")\n";
  EXPECT_NEAR(offset, truth.gnss_time_offset_s, 0.01);
  // The span before the georeference: its frames and the bootstrap's fixes went into the
  // smoothing, and a walk the LiDAR holds is moved by little (the conditioning's correction).
  const auto& span = georef["bootstrap_span"];
  EXPECT_TRUE(span["smoothed"].get<bool>());
  EXPECT_GT(span["frames"].get<int>(), 20);
  EXPECT_GT(span["gnss_fixes"].get<int>(), 20);
  EXPECT_LT(span["correction_max_m"].get<double>(), 0.5);

  // Absolute error in ENU, no alignment: the bootstrap's GNSS error, about a metre.
  const eval::Trajectory enu = eval::read_tum((out / "trajectory_enu.tum").string());
  ASSERT_TRUE(enu.enu_origin.has_value());
  eval::EvalOptions eo;
  eo.align = eval::AlignMode::none;
  const auto r = eval::evaluate(truth.gt, enu, eo);
  std::cout << "campus 20 s LIO+GNSS: ENU 3D RMSE " << r.ate_translation_m.rmse << " m\n";
  EXPECT_GT(r.matched, 150u);
  EXPECT_LT(r.ate_translation_m.rmse, 2.0);

  const auto geojson = nlohmann::json::parse(std::ifstream(out / "trajectory.geojson"));
  const auto& first = geojson["features"][0]["geometry"]["coordinates"][0];
  EXPECT_NEAR(first[0].get<double>(), truth.gt.enu_origin->longitude_deg, 1e-3);  // lon first
  EXPECT_NEAR(first[1].get<double>(), truth.gt.enu_origin->latitude_deg, 1e-3);
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  EXPECT_TRUE(stats["gnss"]["georeferenced"].get<bool>());
  EXPECT_GT(stats["gnss"]["measurements"]["pseudorange"]["used"].get<int>(), 100);
}

// The batch ionosphere: a first pass over the bag's GNSS levels every arc over its whole length
// before the run; the run is georeferenced as the streaming one is, and the log says how many
// arcs it levelled.
TEST(MapPipeline, BatchIonosphereLevelsTheArcsBeforeTheRun) {
  LIVGO_REQUIRE_LIO_LOG();
  auto options = options_for(test::lio_log_dir());
  options.estimator.gnss.enable = true;
  options.estimator.gnss.levelled_ionosphere.batch = true;
  const fs::path out = scratch("batch_ionosphere");
  const auto summary = map_campus_log(options, out);
  ASSERT_TRUE(summary.georeferenced) << summary.gnss_status;
  std::ifstream log(out / "run.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  const auto at = text.find("satellite arcs levelled over their whole length");
  ASSERT_NE(at, std::string::npos) << text;
  // "ionosphere: N satellite arcs ...": more than none.
  const auto colon = text.rfind("ionosphere: ", at);
  ASSERT_NE(colon, std::string::npos);
  EXPECT_GT(std::stoi(text.substr(colon + 12)), 10);
}

// The smoother (handheld preset) replaces the poses after the georeference and moves their
// frames' map points; off, the outputs are the filter's.
TEST(MapPipeline, SmootherReplacesThePosesAfterTheGeoreference) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  options.estimator.smoother.enable = false;
  const fs::path plain_out = scratch("gnss_unsmoothed");
  ASSERT_TRUE(map_campus_log(options, plain_out).georeferenced);
  options.estimator.smoother.enable = true;
  const fs::path smoothed_out = scratch("gnss_smoothed");
  ASSERT_TRUE(map_campus_log(options, smoothed_out).georeferenced);

  const auto plain = nlohmann::json::parse(std::ifstream(plain_out / "georef.json"));
  const auto smoothed = nlohmann::json::parse(std::ifstream(smoothed_out / "georef.json"));
  EXPECT_EQ(plain["smoother"]["poses"].get<int>(), 0);
  const int poses = smoothed["smoother"]["poses"].get<int>();
  const double change = smoothed["smoother"]["position_change_max_m"].get<double>();
  std::cout << "campus 20 s: smoother moved " << poses << " poses by up to " << change << " m\n";
  EXPECT_GT(poses, 20);  // the last seconds, after the georeference
  EXPECT_EQ(smoothed["smoother"]["map_frames"].get<int>(), poses);
  EXPECT_GT(change, 0.0);
  EXPECT_LT(change, 0.5);
  // The last pose is the filter's own; earlier ones after the georeference moved.
  const eval::Trajectory a = eval::read_tum((plain_out / "trajectory_enu.tum").string());
  const eval::Trajectory b = eval::read_tum((smoothed_out / "trajectory_enu.tum").string());
  ASSERT_EQ(a.poses.size(), b.poses.size());
  EXPECT_LT((a.poses.back().position - b.poses.back().position).norm(), 1e-6);
  const size_t mid = a.poses.size() - static_cast<size_t>(poses) / 2;
  EXPECT_GT((a.poses[mid].position - b.poses[mid].position).norm(), 1e-6);
  // Not worse against the truth than the filter by more than a few centimetres.
  const eval::LogTruth truth = eval::read_log_truth(log);
  eval::EvalOptions eo;
  eo.align = eval::AlignMode::none;
  const double ra = eval::evaluate(truth.gt, a, eo).ate_translation_m.rmse;
  const double rb = eval::evaluate(truth.gt, b, eo).ate_translation_m.rmse;
  std::cout << "campus 20 s ENU RMSE: filter " << ra << " m, smoothed " << rb << " m\n";
  EXPECT_LT(rb, ra + 0.05);
}

// A LIO run with lio_map_offset and the smoother: the outputs are the smoothed run and the
// filter's poses are kept beside them; without the map offset neither.
TEST(MapPipeline, LioWithTheMapOffsetIsSmoothedFromTheStart) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = false;
  options.estimator.smoother.enable = true;
  options.estimator.lio_map_offset.enable = false;
  const fs::path plain_out = scratch("lio_no_offset");
  map_campus_log(options, plain_out);
  EXPECT_FALSE(fs::exists(plain_out / "trajectory_filter.tum"));
  const auto plain = nlohmann::json::parse(std::ifstream(plain_out / "stats.json"));
  EXPECT_FALSE(plain.contains("smoother"));

  options.estimator.lio_map_offset.enable = true;
  const fs::path out = scratch("lio_offset");
  const auto summary = map_campus_log(options, out);
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  ASSERT_TRUE(stats.contains("smoother"));
  const int poses = stats["smoother"]["poses"].get<int>();
  EXPECT_GT(poses, static_cast<int>(summary.frames_ok) - 5);
  EXPECT_EQ(stats["smoother"]["map_frames"].get<int>(), poses);
  const eval::Trajectory filtered = eval::read_tum((out / "trajectory_filter.tum").string());
  const eval::Trajectory smoothed = eval::read_tum((out / "trajectory_local.tum").string());
  ASSERT_EQ(filtered.poses.size(), smoothed.poses.size());
  EXPECT_LT((filtered.poses.back().position - smoothed.poses.back().position).norm(), 1e-6);
  // Against the truth (SE3-aligned): not worse than the filter by more than a centimetre.
  const double a = test::lio_ate_m(filtered, log), b = test::lio_ate_m(smoothed, log);
  std::cout << "campus 20 s LIO ATE: filter " << a << " m, smoothed " << b << " m\n";
  EXPECT_LT(b, a + 0.01);
}

// Every re-fit of the time offset after the georeference is in stats.json (gnss.
// time_offset_refinements), and the offset kept stays within the 10 ms asked of it.
TEST(MapPipeline, TimeOffsetRefitsAreOnRecord) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  options.estimator.gnss.refine_time_offset = true;
  options.estimator.gnss.refine_every_s = 2.0;  // the 20 s log has room for a few
  const fs::path out = scratch("gnss_refits");
  ASSERT_TRUE(map_campus_log(options, out).georeferenced);
  const double truth = eval::read_log_truth(log).gnss_time_offset_s;
  const auto georef = nlohmann::json::parse(std::ifstream(out / "georef.json"));
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  const auto& refits = stats["gnss"]["time_offset_refinements"];
  ASSERT_TRUE(refits.is_array());
  ASSERT_GE(refits.size(), 2u);
  for (const auto& refit : refits) {
    EXPECT_TRUE(refit.contains("method") && refit.contains("ok") && refit.contains("sigma_s"));
    EXPECT_GT(refit["t_livo_gpst_s"].get<double>(), 1e9);
    EXPECT_NEAR(refit["in_use_s"].get<double>(), truth, 0.01);
  }
  EXPECT_DOUBLE_EQ(refits.back()["in_use_s"].get<double>(), georef["time_offset_s"].get<double>());
}

// The lever arm the Doppler velocities in the walker's turns give is in georef.json, and on
// 20 s of the campus walk it is closer to the truth than the rig's guess (7 cm off).
TEST(MapPipeline, LeverArmFromTheDopplerIsReported) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  options.estimator.gnss.refine_every_s = 2.0;  // the fit is re-solved with the alignment
  // The log's last 5 s follow the georeference: a shorter high-pass leaves some of them.
  options.estimator.gnss.lever_arm_calibration.high_pass_half_window_s = 1.0;
  const fs::path out = scratch("gnss_lever");
  ASSERT_TRUE(map_campus_log(options, out).georeferenced);
  const eval::LogTruth truth = eval::read_log_truth(log);
  const auto georef = nlohmann::json::parse(std::ifstream(out / "georef.json"));
  const auto& fit = georef["lever_arm_velocity_fit"];
  ASSERT_TRUE(fit["ok"].get<bool>()) << fit.dump();
  const Eigen::Vector3d lever(fit["m"][0].get<double>(), fit["m"][1].get<double>(),
                              fit["m"][2].get<double>());
  const Eigen::Vector3d guess = options.estimator.rig.gnss.lever_arm_guess;
  std::cout << "campus 20 s: lever arm from the Doppler " << lever.transpose() << " (truth "
            << truth.lever_arm.transpose() << ", guess " << guess.transpose() << ")\n";
  EXPECT_GE(fit["samples"].get<int>(), 10);  // 13: the last seconds of the log
  EXPECT_LT((lever - truth.lever_arm).norm(), 0.05);
  EXPECT_LT((lever - truth.lever_arm).norm(), (guess - truth.lever_arm).norm());
  // Reported only: the updates keep the rig's guess.
  EXPECT_NEAR(georef["lever_arm_m"][1].get<double>(), guess.y(), 1e-12);
}

// Without a velocity fit of the time offset the bootstrap waits wait_for_velocity_s after the
// first speed DTW, then georeferences on a looser velocity fit, or on the speed DTW alone (and
// says which in georef.json).
TEST(MapPipeline, BootstrapWaitsForTheVelocityFitBeforeTheSpeedDtwAlone) {
  LIVGO_REQUIRE_LIO_LOG();
  auto options = options_for(test::lio_log_dir());
  options.estimator.gnss.enable = true;
  const fs::path timed_out = scratch("gnss_timed");
  ASSERT_TRUE(map_campus_log(options, timed_out).georeferenced);
  const auto timed = nlohmann::json::parse(std::ifstream(timed_out / "georef.json"));
  EXPECT_EQ(timed["time_offset_method"].get<std::string>(), "IMU velocity change");

  // Never good enough before the wait ends; after it, a looser velocity fit is taken over the
  // speed DTW (max_velocity_sigma_after_wait_s), and with that too at nothing the DTW alone.
  options.estimator.gnss.time_calibration.max_velocity_sigma_s = 1e-9;
  options.estimator.gnss.time_calibration.wait_for_velocity_s = 3.0;
  for (const bool loose_after_wait : {true, false}) {
    auto& tc = options.estimator.gnss.time_calibration;
    if (!loose_after_wait) tc.max_velocity_sigma_after_wait_s = 1e-9;
    const fs::path waited_out = scratch(loose_after_wait ? "gnss_waited_loose" : "gnss_waited");
    const auto summary = map_campus_log(options, waited_out);
    ASSERT_TRUE(summary.georeferenced) << summary.gnss_status;
    const auto waited = nlohmann::json::parse(std::ifstream(waited_out / "georef.json"));
    EXPECT_EQ(waited["time_offset_method"].get<std::string>(),
              loose_after_wait ? "IMU velocity change" : "speed DTW");
    const double delay = waited["initialized_at_livo_gpst_s"].get<double>() -
                         timed["initialized_at_livo_gpst_s"].get<double>();
    EXPECT_GT(delay, 3.0 - 0.2) << "georeferenced without waiting";
    EXPECT_LT(delay, 3.0 + 2.5) << "waited past the next attempt (init_retry_s) after the limit";
  }
}

// A GNSS clock 0.6 s ahead of the recorder: each epoch reaches the estimator 0.6 s after its
// LIVO time, longer than gnss.max_latency_s (0.2 s); the LiDAR frames wait for it, so epochs
// are fused (before, every epoch after the georeference was dropped as late).
TEST(MapPipeline, GnssClockFarAheadOfTheRecorderIsStillFused) {
  const std::string log = LIVGO_OFFSET_LOG;
  if (!fs::exists(log + "/log.bag")) GTEST_SKIP() << log << " missing: run through ctest (fixture simulate.campus_offset_log)";
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  const fs::path out = scratch("gnss_offset");
  pipeline::MapRequest request;
  request.bag_path = log + "/log.bag";
  request.output_dir = out.string();
  Progress progress;
  CancelToken cancel;
  const auto summary = pipeline::run_map(request, options, progress, cancel);
  ASSERT_TRUE(summary.georeferenced) << summary.gnss_status;
  const auto georef = nlohmann::json::parse(std::ifstream(out / "georef.json"));
  EXPECT_NEAR(georef["time_offset_s"].get<double>(), 0.6, 0.02);
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  // Only epochs of the moment the georeference switches the wait on can be late.
  const auto& drops = stats["estimator_drops"];
  const char* late = "gnss: epoch arrived after its time was processed (raise gnss.max_latency_s)";
  EXPECT_LE(drops.contains(late) ? drops[late].get<int>() : 0, 5) << drops.dump();
  // 10 Hz GNSS from the georeference (about 14 s in) to the end of the 20 s walk.
  EXPECT_GT(summary.gnss_epochs_fused, 40u);
}

// GNSS switched on but the bag has no GNSS topic: the run is LIO, and says why.
TEST(MapPipeline, GnssWithoutGnssDataRunsAsLio) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  auto options = options_for(log);
  options.estimator.gnss.enable = true;
  options.estimator.rig.topics.gnss_meas = "/no/such/topic";
  const fs::path out = scratch("gnss_missing");
  const auto summary = map_campus_log(options, out, 4.0);
  EXPECT_FALSE(summary.georeferenced);
  EXPECT_NE(summary.gnss_status.find("/no/such/topic"), std::string::npos) << summary.gnss_status;
  EXPECT_TRUE(fs::exists(out / "trajectory_local.tum"));
  EXPECT_FALSE(fs::exists(out / "trajectory_enu.tum"));
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  EXPECT_FALSE(stats["gnss"]["georeferenced"].get<bool>());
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
    // ... and which topics the bag has instead.
    EXPECT_NE(std::string(e.what()).find("/livox/avia/imu"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

// GNSS that never yields a usable solution (here: a C/N0 mask nothing passes): the run is
// LIO, and stats.json says why.
TEST(MapPipeline, GnssThatNeverPassesLeavesAReason) {
  LIVGO_REQUIRE_LIO_LOG();
  const std::string log = test::lio_log_dir();
  const auto options = pipeline::load_map_options(
      log + "/livgo.yaml", {"gnss.enable=true", "gnss.spp.mask.min_cn0_dbhz=99"});
  const fs::path out = scratch("gnss_never");
  const auto summary = map_campus_log(options, out, 6.0);
  EXPECT_FALSE(summary.georeferenced);
  const auto stats = nlohmann::json::parse(std::ifstream(out / "stats.json"));
  const std::string status = stats["gnss"]["status"].get<std::string>();
  EXPECT_NE(status.find("no GNSS solution"), std::string::npos) << status;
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

namespace livgo {
namespace {

// `livgo map` stopped by Ctrl-C (SIGINT) once it reports 10 %: it writes what it mapped, says
// so in stats.json, and exits 130.
TEST(MapCli, InterruptWritesWhatWasMappedAndExits130) {
  LIVGO_REQUIRE_LIO_LOG();
  const fs::path out = fs::temp_directory_path() / "livgo_pipeline_test" / "interrupted";
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = test::lio_log_dir();
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], 2);
    dup2(pipe_fds[1], 1);
    close(pipe_fds[0]);
    const std::string bin = std::string(LIVGO_BINARY_DIR) + "/livgo";
    const std::string config = log + "/livgo.yaml", bag = log + "/log.bag", dir = out.string();
    execl(bin.c_str(), bin.c_str(), "map", "--config", config.c_str(), "--bag", bag.c_str(), "-o", dir.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fds[1]);
  std::string output;
  bool sent = false;
  char buf[512];
  for (ssize_t n; (n = read(pipe_fds[0], buf, sizeof buf)) > 0;) {
    output.append(buf, static_cast<size_t>(n));
    if (!sent && output.find(" 10% mapping") != std::string::npos) {
      kill(pid, SIGINT);
      sent = true;
    }
  }
  close(pipe_fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(sent) << output;
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 130) << output;
  EXPECT_NE(output.find("interrupted"), std::string::npos) << output;
  std::ifstream in(out / "stats.json");
  ASSERT_TRUE(in) << "no outputs after the interrupt\n" << output;
  const auto stats = nlohmann::json::parse(in);
  EXPECT_TRUE(stats["interrupted"].get<bool>());
  EXPECT_LT(stats["log_seconds"].get<double>(), 19.0);
  EXPECT_GT(stats["frames"]["ok"].get<int>(), 5);
  EXPECT_GT(eval::read_tum((out / "trajectory_local.tum").string()).poses.size(), 5u);
  EXPECT_TRUE(fs::exists(out / "map.ply"));
}

}  // namespace
}  // namespace livgo
