// GNSS-to-LIVO time offset from speed sequences (estimate_time_offset): a synthetic speed
// profile sampled by LIVO at 10 Hz and by GNSS shifted in time, with small speed noise; and
// the inputs that must be refused (constant speed, short span, truth outside the band,
// unordered samples).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/config.hpp"
#include "estimator/fusion/time_calibration.hpp"

namespace livgo::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

double true_speed(double t) {
  return 1.5 + 0.5 * std::sin(2 * kPi * t / 7.0) + 0.3 * std::sin(2 * kPi * t / 2.3);
}

// Samples tagged t0 + k/rate on the sequence's own clock over `duration`; the speed is the
// truth at LIVO time tag - offset (offset = t_gnss - t_livo; zero for the LIVO sequence).
std::vector<SpeedSample> sample(double rate_hz, double t0, double duration, double offset,
                                double noise, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<SpeedSample> out;
  for (int k = 0; t0 + k / rate_hz < duration; ++k) {
    const double t = t0 + k / rate_hz;
    out.push_back({t, true_speed(t - offset) + noise * n(rng)});
  }
  return out;
}

struct Case {
  double offset_s;
  double gnss_rate_hz;
  double gnss_phase_s;
};

class RecoversOffset : public ::testing::TestWithParam<Case> {};

TEST_P(RecoversOffset, WithinFiveMilliseconds) {
  const Case c = GetParam();
  std::mt19937 rng(7);
  const auto livo = sample(10.0, 0.0, 60.0, 0.0, 0.0, rng);
  const auto gnss = sample(c.gnss_rate_hz, c.gnss_phase_s, 60.0, c.offset_s, 0.02, rng);
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, TimeCalibrationOptions{});
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.offset_s, c.offset_s, 0.005);
  EXPECT_NEAR(e.dtw_offset_s, c.offset_s, 0.05);  // inside the refinement window
  EXPECT_LT(e.rms_mps, 0.03);                      // about the 0.02 m/s noise
  EXPECT_GT(e.samples, static_cast<int>(0.9 * static_cast<double>(gnss.size())));
}

INSTANTIATE_TEST_SUITE_P(TimeCalibration, RecoversOffset,
                         ::testing::Values(Case{0.12, 10.0, 0.0}, Case{-0.3, 10.0, 0.0},
                                           Case{0.12, 5.0, 0.037}, Case{-0.3, 5.0, 0.137},
                                           // GNSS only over the last 40 s of the LIVO run
                                           Case{-0.3, 10.0, 20.043}));

TEST(TimeCalibration, ConstantSpeedIsRefused) {
  std::vector<SpeedSample> livo, gnss;
  for (int k = 0; k < 600; ++k) {
    livo.push_back({0.1 * k, 2.0});
    gnss.push_back({0.1 * k + 0.05, 2.0});
  }
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, TimeCalibrationOptions{});
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("speed"), std::string::npos) << e.reason;
}

TEST(TimeCalibration, ShortSpanIsRefused) {
  std::mt19937 rng(1);
  const auto livo = sample(10.0, 0.0, 60.0, 0.0, 0.0, rng);
  const auto gnss = sample(10.0, 10.0, 14.0, 0.12, 0.02, rng);  // 4 s
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, TimeCalibrationOptions{});
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("span"), std::string::npos) << e.reason;
}

TEST(TimeCalibration, OffsetOutsideTheBandIsRefused) {
  std::mt19937 rng(3);
  const auto livo = sample(10.0, 0.0, 60.0, 0.0, 0.0, rng);
  const auto gnss = sample(10.0, 0.0, 60.0, 0.5, 0.02, rng);
  TimeCalibrationOptions options;
  options.max_offset_s = 0.05;
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, options);
  EXPECT_FALSE(e.ok) << "offset " << e.offset_s << " rms " << e.rms_mps;
  EXPECT_FALSE(e.reason.empty());
  EXPECT_LE(std::abs(e.offset_s), 0.05 + 1e-9);
}

TEST(TimeCalibration, UnorderedOrEmptyInputIsRefused) {
  std::mt19937 rng(5);
  const auto livo = sample(10.0, 0.0, 60.0, 0.0, 0.0, rng);
  auto gnss = sample(10.0, 0.0, 60.0, 0.12, 0.02, rng);
  const TimeCalibrationOptions options;

  auto repeated = gnss;
  repeated[100].t_s = repeated[99].t_s;
  EXPECT_FALSE(estimate_time_offset(livo, repeated, options).ok);
  auto swapped = livo;
  std::swap(swapped[10], swapped[11]);
  EXPECT_FALSE(estimate_time_offset(swapped, gnss, options).ok);
  EXPECT_FALSE(estimate_time_offset({}, gnss, options).ok);
  EXPECT_FALSE(estimate_time_offset(livo, {}, options).ok);
}

TEST(TimeCalibration, NoOverlapIsRefused) {
  std::mt19937 rng(9);
  const auto livo = sample(10.0, 0.0, 30.0, 0.0, 0.0, rng);
  const auto gnss = sample(10.0, 40.0, 70.0, 0.0, 0.02, rng);
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, TimeCalibrationOptions{});
  EXPECT_FALSE(e.ok);
  EXPECT_FALSE(e.reason.empty());
}

// ---- refine_time_offset_by_velocity ----

// A racetrack at constant speed (a UAV at cruise: 20 m/s, 200 m straights, 100 m turn radius)
// and, for comparison, a straight line at constant velocity.
Eigen::Vector3d racetrack_velocity(double t) {
  const double v = 20.0, straight = 200.0, radius = 100.0;
  const double turn = kPi * radius, lap = 2.0 * (straight + turn);
  double s = std::fmod(v * t, lap);
  double heading = 0.0;
  if (s < straight) {
    heading = 0.0;
  } else if ((s -= straight) < turn) {
    heading = s / radius;
  } else if ((s -= turn) < straight) {
    heading = kPi;
  } else {
    heading = kPi + (s - straight) / radius;
  }
  return Eigen::Vector3d(v * std::cos(heading), v * std::sin(heading), 0.3 * std::sin(0.2 * t));
}

std::vector<VelocitySample> sample_velocity(double rate_hz, double t0, double duration,
                                            double offset, double noise, bool straight,
                                            std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<VelocitySample> out;
  for (int k = 0; t0 + k / rate_hz < duration; ++k) {
    const double t = t0 + k / rate_hz;
    const Eigen::Vector3d v = straight ? Eigen::Vector3d(20.0, 1.0, 0.0) : racetrack_velocity(t - offset);
    out.push_back({t, v + noise * Eigen::Vector3d(n(rng), n(rng), n(rng))});
  }
  return out;
}

TEST(TimeCalibration, VelocityTimesAConstantSpeedTurn) {
  std::mt19937 rng(21);
  const auto livo = sample_velocity(10.0, 0.0, 60.0, 0.0, 0.02, false, rng);
  const auto gnss = sample_velocity(10.0, 0.013, 60.0, 0.12, 0.05, false, rng);
  // The speed is constant: the speed DTW has nothing to go on.
  std::vector<SpeedSample> livo_speed, gnss_speed;
  for (const auto& s : livo) livo_speed.push_back({s.t_s, s.velocity_mps.norm()});
  for (const auto& s : gnss) gnss_speed.push_back({s.t_s, s.velocity_mps.norm()});
  EXPECT_FALSE(estimate_time_offset(livo_speed, gnss_speed, TimeCalibrationOptions{}).ok);
  // The velocity, started 40 ms off (as the UAV's speed DTW), finds it.
  const TimeOffsetEstimate e =
      refine_time_offset_by_velocity(livo, gnss, 0.08, TimeCalibrationOptions{});
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_EQ(e.method, TimeOffsetEstimate::Method::velocity);
  EXPECT_NEAR(e.offset_s, 0.12, 0.002);
  EXPECT_GT(e.sigma_s, 0.0);
  EXPECT_LT(e.sigma_s, 0.002);
  // The standard error is honest: the error is within a few sigma.
  EXPECT_LT(std::abs(e.offset_s - 0.12), 4.0 * e.sigma_s + 1e-4);
  EXPECT_NEAR(e.rms_mps, 0.05 * std::sqrt(3.0), 0.02);
}

TEST(TimeCalibration, VelocityRefusesAStraightLine) {
  std::mt19937 rng(22);
  const auto livo = sample_velocity(10.0, 0.0, 60.0, 0.0, 0.02, true, rng);
  const auto gnss = sample_velocity(10.0, 0.0, 60.0, 0.12, 0.05, true, rng);
  const TimeOffsetEstimate e =
      refine_time_offset_by_velocity(livo, gnss, 0.1, TimeCalibrationOptions{});
  EXPECT_FALSE(e.ok);
  EXPECT_FALSE(e.reason.empty());
}

TEST(TimeCalibration, VelocityRefusesBadInput) {
  std::mt19937 rng(23);
  const auto livo = sample_velocity(10.0, 0.0, 30.0, 0.0, 0.02, false, rng);
  auto gnss = sample_velocity(10.0, 0.0, 30.0, 0.12, 0.05, false, rng);
  EXPECT_FALSE(refine_time_offset_by_velocity({}, gnss, 0.1, TimeCalibrationOptions{}).ok);
  EXPECT_FALSE(refine_time_offset_by_velocity(livo, {}, 0.1, TimeCalibrationOptions{}).ok);
  std::swap(gnss[3], gnss[4]);
  EXPECT_FALSE(refine_time_offset_by_velocity(livo, gnss, 0.1, TimeCalibrationOptions{}).ok);
  // A truth beyond the window: the minimum sits on its edge.
  const auto far = sample_velocity(10.0, 0.0, 30.0, 0.5, 0.05, false, rng);
  const TimeOffsetEstimate e = refine_time_offset_by_velocity(livo, far, 0.1, TimeCalibrationOptions{});
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("edge"), std::string::npos) << e.reason;
  EXPECT_TRUE(e.at_search_edge);
  // The bootstrap then searches the whole band (the fusion's try_initialize): found there.
  TimeCalibrationOptions wide;
  wide.velocity_window_s = wide.max_offset_s;
  const TimeOffsetEstimate w = refine_time_offset_by_velocity(livo, far, 0.0, wide);
  ASSERT_TRUE(w.ok) << w.reason;
  EXPECT_FALSE(w.at_search_edge);
  EXPECT_NEAR(w.offset_s, 0.5, 0.005);
}

// ---- high_pass: the IMU's own velocity changes after the georeference ----

TEST(TimeCalibration, HighPassRemovesAConstantAndADriftAndDropsTheEnds) {
  std::vector<VelocitySample> s;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    s.push_back({t, Eigen::Vector3d(3.0, -1.0 + 0.2 * t, 0.5) + Eigen::Vector3d(0, 0, std::sin(2.0 * t))});
  }
  const std::vector<VelocitySample> h = high_pass(s, 1.0);
  ASSERT_EQ(h.size(), 81u);  // 1 s dropped at each end
  EXPECT_NEAR(h.front().t_s, 1.0, 1e-9);
  EXPECT_NEAR(h.back().t_s, 9.0, 1e-9);
  for (const VelocitySample& v : h) {
    // A constant and a linear drift (an integrated bias) vanish under a centred mean.
    EXPECT_NEAR(v.velocity_mps.x(), 0.0, 1e-9);
    EXPECT_NEAR(v.velocity_mps.y(), 0.0, 1e-9);
    // The oscillation stays, less its window mean: sin(2t) times the mean of cos(2u) over
    // the 21 offsets u = -1, -0.9, ..., 1.
    double mean_cos = 0.0;
    for (int j = -10; j <= 10; ++j) mean_cos += std::cos(0.2 * j) / 21.0;
    EXPECT_NEAR(v.velocity_mps.z(), std::sin(2.0 * v.t_s) * (1.0 - mean_cos), 1e-9);
  }
  EXPECT_TRUE(high_pass(s, 6.0).empty());  // no sample with its window inside
  EXPECT_TRUE(high_pass({}, 1.0).empty());
  EXPECT_TRUE(high_pass(s, 0.0).empty());
}

TEST(TimeCalibration, ImuVelocityChangeTimesTheOffsetThroughABiasDrift) {
  // LIVO: the IMU-integrated velocity, off by a constant and a bias ramp of 0.02 m/s^2 (a
  // 1.2 m/s drift over the minute); GNSS 0.12 s late. Straight through the fit the drift
  // spoils it; high-passed both, the turns time the offset.
  std::mt19937 rng(24);
  auto livo = sample_velocity(10.0, 0.0, 60.0, 0.0, 0.005, false, rng);
  for (auto& s : livo) s.velocity_mps += Eigen::Vector3d(1.5, -0.7, 0.2) + 0.02 * s.t_s * Eigen::Vector3d(1, 1, 0);
  const auto gnss = sample_velocity(10.0, 0.0, 60.0, 0.12, 0.05, false, rng);
  TimeCalibrationOptions raw_options;
  raw_options.imu_high_pass_half_window_s = 0.0;
  const TimeOffsetEstimate raw = refine_time_offset(livo, gnss, 0.1, raw_options);
  EXPECT_EQ(raw.method, TimeOffsetEstimate::Method::velocity);
  EXPECT_FALSE(raw.ok && std::abs(raw.offset_s - 0.12) < 0.005);
  const TimeOffsetEstimate e = refine_time_offset(livo, gnss, 0.1, TimeCalibrationOptions{});
  EXPECT_EQ(e.method, TimeOffsetEstimate::Method::imu_velocity_change);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.offset_s, 0.12, 0.003);
  EXPECT_LT(std::abs(e.offset_s - 0.12), 4.0 * e.sigma_s + 1e-4);
}

TEST(TimeCalibration, GapsInTheGnssDoNotBiasTheImuVelocityFit) {
  // The same drifting IMU velocity, and GNSS with a 1.5 s gap every 10 s (epochs without a
  // solution), some of them in the turns' 4 m/s^2. Filtered apart, each GNSS sample by a
  // gap lost the acceleration times the shift of its window's centre; the difference
  // high-passed over the GNSS samples has no such term.
  std::mt19937 rng(25);
  auto livo = sample_velocity(10.0, 0.0, 60.0, 0.0, 0.005, false, rng);
  for (auto& s : livo) s.velocity_mps += Eigen::Vector3d(1.5, -0.7, 0.2) + 0.02 * s.t_s * Eigen::Vector3d(1, 1, 0);
  std::vector<VelocitySample> gnss;
  for (const VelocitySample& g : sample_velocity(10.0, 0.0, 60.0, 0.12, 0.05, false, rng)) {
    if (std::fmod(g.t_s, 10.0) < 3.0 || std::fmod(g.t_s, 10.0) >= 4.5) gnss.push_back(g);
  }
  const TimeOffsetEstimate e = refine_time_offset(livo, gnss, 0.1, TimeCalibrationOptions{});
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.offset_s, 0.12, 0.003);
  EXPECT_LT(e.rms_mps, 0.1);  // the GNSS's 0.05 m/s per axis: sqrt(3) 0.05 = 0.087
  // What filtering each series on its own gives on the same data.
  const double w = TimeCalibrationOptions{}.imu_high_pass_half_window_s;
  const TimeOffsetEstimate apart =
      refine_time_offset_by_velocity(high_pass(livo, w), high_pass(gnss, w), 0.1, TimeCalibrationOptions{});
  EXPECT_GT(apart.rms_mps, 2.0 * e.rms_mps);
}

TEST(TimeCalibration, OptionsBindFromYaml) {
  const Config config = Config::from_string(
      "gnss_time_calibration:\n  max_offset_s: 0.3\n  grid_s: 0.01\n", "test.yaml");
  const auto options = config.get<TimeCalibrationOptions>("gnss_time_calibration");
  EXPECT_DOUBLE_EQ(options.max_offset_s, 0.3);
  EXPECT_DOUBLE_EQ(options.grid_s, 0.01);
  EXPECT_DOUBLE_EQ(options.min_span_s, TimeCalibrationOptions{}.min_span_s);
  EXPECT_THROW(Config::from_string("gnss_time_calibration:\n  max_ofset_s: 0.3\n", "test.yaml")
                   .get<TimeCalibrationOptions>("gnss_time_calibration"),
               Error);
}

}  // namespace
}  // namespace livgo::fusion
