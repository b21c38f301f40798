// The estimator on the simulated campus log with broken input spliced in: all-NaN scans, scans
// entirely inside the blind distance, a multi-second IMU gap, a timestamp jump backwards.
// Whatever happens it must skip or re-localise with a reason, and never produce a NaN state.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <variant>

#include "core/error.hpp"
#include "estimator/esikf/state.hpp"
#include "estimator/estimator.hpp"
#include "ingest/merged_stream.hpp"
#include "ingest/rosbag_source.hpp"
#include "pipeline/map_pipeline.hpp"
#include "tests/pipeline/lio_test_support.hpp"

namespace livgo {
namespace {

struct Log {
  std::vector<ingest::SensorMessage> messages;  // IMU and LiDAR only, in stream order
  EstimatorOptions options;
};

const Log& campus_log() {
  static const Log log = [] {
    Log l;
    const std::string dir = test::lio_log_dir();
    l.options = pipeline::load_map_options(dir + "/livgo.yaml").estimator;
    ingest::MergedStream stream;
    stream.add(std::make_unique<ingest::RosbagSource>(
        dir + "/log.bag", ingest::RosbagSourceOptions::from_rig(l.options.rig)));
    while (auto m = stream.next()) {
      if (std::holds_alternative<ImuSample>(m->data) || std::holds_alternative<LidarScan>(m->data)) {
        l.messages.push_back(std::move(*m));
      }
    }
    return l;
  }();
  return log;
}

struct RunResult {
  std::vector<FrameResult> frames;
  std::vector<std::string> events;
  eval::Trajectory trajectory;
};

// Feeds the log through `edit` (which may change or drop a message: return false to drop),
// with the log's options or `options`.
template <class Edit>
RunResult run(Edit&& edit, const EstimatorOptions* options = nullptr) {
  const Log& log = campus_log();
  Estimator estimator(options ? *options : log.options);
  RunResult r;
  auto drain = [&] {
    FrameResult f;
    while (estimator.pop_result(f)) {
      if (f.status != FrameStatus::skipped &&
          (r.trajectory.poses.empty() || r.trajectory.poses.back().time < f.t)) {
        eval::StampedPose p;
        p.time = f.t;
        p.position = f.state.p;
        p.orientation = Eigen::Quaterniond(f.state.R);
        r.trajectory.poses.push_back(p);
      }
      f.points_world.clear();  // keep memory small
      r.frames.push_back(std::move(f));
    }
    for (auto& e : estimator.take_events()) r.events.push_back(std::move(e));
  };
  for (const auto& original : log.messages) {
    ingest::SensorMessage m = original;
    if (!edit(m)) continue;
    if (auto* imu = std::get_if<ImuSample>(&m.data)) estimator.feed_imu(*imu);
    if (auto* scan = std::get_if<LidarScan>(&m.data)) estimator.feed_lidar(std::move(*scan));
    drain();
  }
  estimator.finish();
  drain();
  return r;
}

double log_seconds(const ingest::SensorMessage& m) {
  return diff_seconds(m.t, campus_log().messages.front().t);
}

void expect_all_finite(const RunResult& r) {
  for (const auto& f : r.frames) {
    ASSERT_TRUE(esikf::is_valid(f.state)) << "frame at " << f.t.to_iso_gpst() << " "
                                          << to_string(f.status) << " " << f.reason;
    ASSERT_TRUE(f.covariance.allFinite());
  }
}

size_t count_reason(const RunResult& r, const std::string& part) {
  size_t n = 0;
  for (const auto& f : r.frames) n += f.reason.find(part) != std::string::npos;
  return n;
}

TEST(EstimatorRobustness, CleanLogIsAccurate) {
  LIVGO_REQUIRE_LIO_LOG();
  const RunResult r = run([](ingest::SensorMessage&) { return true; });
  expect_all_finite(r);
  EXPECT_LT(test::lio_ate_m(r.trajectory, test::lio_log_dir()), 0.05);
}

TEST(EstimatorRobustness, AllNaNScansAreSkippedWithAReason) {
  LIVGO_REQUIRE_LIO_LOG();
  const RunResult r = run([](ingest::SensorMessage& m) {
    if (auto* scan = std::get_if<LidarScan>(&m.data); scan && log_seconds(m) > 8 && log_seconds(m) < 9) {
      for (auto& p : scan->points) p.x = p.y = p.z = NAN;
    }
    return true;
  });
  expect_all_finite(r);
  EXPECT_GE(count_reason(r, "usable points"), 8u);
  // A second of IMU-only odometry while walking costs little.
  EXPECT_LT(test::lio_ate_m(r.trajectory, test::lio_log_dir()), 0.2);
}

TEST(EstimatorRobustness, ScansInsideTheBlindDistanceAreSkipped) {
  LIVGO_REQUIRE_LIO_LOG();
  const RunResult r = run([](ingest::SensorMessage& m) {
    if (auto* scan = std::get_if<LidarScan>(&m.data); scan && log_seconds(m) > 10 && log_seconds(m) < 10.5) {
      for (auto& p : scan->points) p.x = p.y = p.z = 0.01f;
    }
    return true;
  });
  expect_all_finite(r);
  EXPECT_GE(count_reason(r, "blind distance"), 4u);
}

TEST(EstimatorRobustness, ImuGapOfSeveralSecondsRelocalises) {
  LIVGO_REQUIRE_LIO_LOG();
  const RunResult r = run([](ingest::SensorMessage& m) {
    return !(std::holds_alternative<ImuSample>(m.data) && log_seconds(m) > 9 && log_seconds(m) < 12);
  });
  expect_all_finite(r);
  bool gap_reported = false;
  for (const auto& e : r.events) gap_reported |= e.find("IMU gap") != std::string::npos;
  EXPECT_TRUE(gap_reported);
  EXPECT_GE(count_reason(r, "IMU gap"), 20u);
  // After the gap the LiDAR re-localises in the existing map: the trajectory stays usable.
  EXPECT_LT(test::lio_ate_m(r.trajectory, test::lio_log_dir()), 0.5);
}

// voxel_map.laid_position_sigma_max_m reaches the points the estimator lays. With every
// position direction left to the IMU (a floor no scan reaches) the position sigma grows by
// dead reckoning; laid with all of it, the map gives later scans less information than laid
// with the cap, the corridor's exit in miniature.
TEST(EstimatorRobustness, LaidPointsInheritTheCappedPositionCovariance) {
  LIVGO_REQUIRE_LIO_LOG();
  const auto late_lambda = [&](double cap) {
    EstimatorOptions o = campus_log().options;
    o.lidar_update.min_information = 1e12;
    o.voxel_map.laid_position_sigma_max_m = cap;
    // The map offset would take the position's error after 15 s of this (lio_map_offset: the
    // points are then laid at the pose, with no covariance along the dropped directions).
    o.lio_map_offset.enable = false;
    const RunResult r = run([](ingest::SensorMessage&) { return true; }, &o);
    expect_all_finite(r);
    std::vector<double> lambda;
    for (const auto& f : r.frames) {
      if (f.status == FrameStatus::ok && diff_seconds(f.t, campus_log().messages.front().t) > 15) {
        lambda.push_back(f.degeneracy.lambda_min_position);
      }
    }
    EXPECT_GT(lambda.size(), 10u);
    std::sort(lambda.begin(), lambda.end());
    return lambda.empty() ? 0.0 : lambda[lambda.size() / 2];
  };
  const double uncapped = late_lambda(-1.0);
  const double capped = late_lambda(0.05);
  const double wide = late_lambda(1e3);  // above every sigma: no cap, up to rounding
  EXPECT_NEAR(wide, uncapped, 1e-3 * uncapped);
  EXPECT_GT(capped, 10.0 * uncapped);  // 11530 against 16 m^-2 when written
}

// A stretch length no stretch can have is refused when the estimator is made, not at the
// first weak frame.
TEST(EstimatorRobustness, MapOffsetStretchLengthMustBeFinite) {
  EstimatorOptions o;
  for (const double s : {0.0, 15.0}) {
    o.lio_map_offset.min_weak_s = s;
    EXPECT_NO_THROW(Estimator{o}) << s;
  }
  for (const double s : {-1.0, std::nan(""), HUGE_VAL}) {
    o.lio_map_offset.min_weak_s = s;
    EXPECT_THROW(Estimator{o}, Error) << s;
  }
}

// lio_map_offset ties the map offset to the position only once a weak stretch has lasted
// min_weak_s: with every position direction left to the IMU (a floor no scan reaches) the
// offset keeps its start-up sigma (1 mm) for the first 5 s, then follows the position's
// dead-reckoned sigma; never with a longer threshold.
TEST(EstimatorRobustness, MapOffsetFollowsThePoseOnlyInALongWeakStretch) {
  LIVGO_REQUIRE_LIO_LOG();
  const auto offset_sigma = [&](double min_weak_s) {
    EstimatorOptions o = campus_log().options;
    o.lidar_update.min_information = 1e12;
    o.lio_map_offset.enable = true;
    o.lio_map_offset.min_weak_s = min_weak_s;
    const RunResult r = run([](ingest::SensorMessage&) { return true; }, &o);
    expect_all_finite(r);
    std::vector<std::pair<double, double>> out;  // (seconds in, offset sigma / position sigma)
    for (const auto& f : r.frames) {
      if (f.status != FrameStatus::ok) continue;
      const double t = diff_seconds(f.t, campus_log().messages.front().t);
      const double so = std::sqrt(f.covariance(esikf::idx::map_offset, esikf::idx::map_offset));
      const double sp = std::sqrt(f.covariance(esikf::idx::pos, esikf::idx::pos));
      out.emplace_back(t, so / sp);
    }
    return out;
  };
  const auto tied = offset_sigma(5.0);
  ASSERT_GT(tied.size(), 50u);
  int early = 0, late = 0;
  for (const auto& [t, ratio] : tied) {
    if (t < 4.0) {
      ++early;
      EXPECT_LT(ratio, 0.5) << t;
    } else if (t > 8.0) {
      ++late;
      EXPECT_NEAR(ratio, 1.0, 1e-3) << t;
    }
  }
  EXPECT_GT(early, 10);
  EXPECT_GT(late, 10);
  for (const auto& [t, ratio] : offset_sigma(1e9)) {
    if (t > 8.0) EXPECT_LT(ratio, 0.5) << t;
  }
}

// lidar_update.hold_accel_bias_until_turn_deg reaches the update: the 20 s log walks one
// heading, so with the hold the horizontal accelerometer bias keeps its prior's sigma to the
// end; with a threshold the gait's sway passes it is released (and says so) and the LiDAR's
// frames make the filter surer of it, as they do without the hold.
TEST(EstimatorRobustness, HorizontalAccelBiasIsHeldUntilTheRigTurns) {
  LIVGO_REQUIRE_LIO_LOG();
  const auto last_horizontal_sigma = [&](double turn_deg, size_t* released) {
    EstimatorOptions o = campus_log().options;
    o.lidar_update.hold_accel_bias_until_turn_deg = turn_deg;
    const RunResult r = run([](ingest::SensorMessage&) { return true; }, &o);
    expect_all_finite(r);
    *released = 0;
    for (const auto& e : r.events) *released += e.find("the rig has turned") != std::string::npos;
    const FrameResult& f = r.frames.back();
    const Eigen::Matrix<double, 3, 2> B = f.state.R.transpose() * esikf::s2_basis(f.state.gravity);
    const Eigen::Matrix2d horizontal =
        B.transpose() *
        f.covariance.block<3, 3>(esikf::idx::accel_bias, esikf::idx::accel_bias) * B;
    return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(horizontal).eigenvalues()[0]);
  };
  const double prior = campus_log().options.imu_init.accel_bias_sigma_mps2;
  size_t released = 0;
  const double held = last_horizontal_sigma(20.0, &released);
  EXPECT_EQ(released, 0u);
  EXPECT_GT(held, 0.98 * prior);
  const double sway = last_horizontal_sigma(0.2, &released);
  EXPECT_EQ(released, 1u);
  const double off = last_horizontal_sigma(0.0, &released);
  EXPECT_EQ(released, 0u);
  // When written: held 10.04, released at the sway 9.37, never held 8.79 mm/s^2 (prior 10).
  EXPECT_LT(off, 0.95 * held) << "prior " << prior;
  EXPECT_LT(sway, 0.97 * held) << "prior " << prior;
}

TEST(EstimatorRobustness, TimestampJumpBackwardsIsDropped) {
  LIVGO_REQUIRE_LIO_LOG();
  const RunResult r = run([](ingest::SensorMessage& m) {
    const double t = log_seconds(m);
    if (t > 7 && t < 7.3) {
      // 0.3 s of both sensors stamped 5 s in the past.
      if (auto* imu = std::get_if<ImuSample>(&m.data)) imu->t = imu->t.add_seconds(-5.0);
      if (auto* scan = std::get_if<LidarScan>(&m.data)) scan->start = scan->start.add_seconds(-5.0);
    }
    return true;
  });
  expect_all_finite(r);
  EXPECT_GE(count_reason(r, "backwards"), 2u);
  EXPECT_LT(test::lio_ate_m(r.trajectory, test::lio_log_dir()), 0.2);
}

}  // namespace
}  // namespace livgo
