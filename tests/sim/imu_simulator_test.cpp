#include "sim/imu_simulator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/config.hpp"
#include "core/lie.hpp"
#include "sim/path_trajectory.hpp"

namespace livgo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

ImuNoiseOptions noise_free() {
  ImuNoiseOptions o;
  o.enable_noise = false;
  return o;
}

// Strapdown integration of bias-corrected IMU samples, classical RK4 on (q, v, p) with a step
// of two sample intervals so that the middle sample is the RK4 mid-point.
struct NavState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct NavRate {
  Eigen::Vector4d q;  // quaternion coefficients (x, y, z, w)
  Eigen::Vector3d v, p;
};

NavRate rate(const NavState& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
             double gravity) {
  const Eigen::Quaterniond unit = x.q.normalized();
  NavRate d;
  d.q = 0.5 * (x.q * Eigen::Quaterniond(0.0, gyro.x(), gyro.y(), gyro.z())).coeffs();
  d.v = unit.toRotationMatrix() * accel + Eigen::Vector3d(0.0, 0.0, -gravity);
  d.p = x.v;
  return d;
}

NavState advance(const NavState& x, const NavRate& d, double dt) {
  NavState out;
  out.q.coeffs() = x.q.coeffs() + dt * d.q;
  out.v = x.v + dt * d.v;
  out.p = x.p + dt * d.p;
  return out;
}

NavState rk4_step(const NavState& x, const ImuSample& s0, const ImuSample& s1, const ImuSample& s2,
                  const Eigen::Vector3d& bg, const Eigen::Vector3d& ba, double step,
                  double gravity) {
  const NavRate k1 = rate(x, s0.gyro - bg, s0.accel - ba, gravity);
  const NavRate k2 = rate(advance(x, k1, step / 2), s1.gyro - bg, s1.accel - ba, gravity);
  const NavRate k3 = rate(advance(x, k2, step / 2), s1.gyro - bg, s1.accel - ba, gravity);
  const NavRate k4 = rate(advance(x, k3, step), s2.gyro - bg, s2.accel - ba, gravity);
  NavState out;
  out.q.coeffs() = x.q.coeffs() + step / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
  out.q.normalize();
  out.v = x.v + step / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  out.p = x.p + step / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
  return out;
}

TEST(ImuSimulator, NoiseFreeSamplesIntegrateBackToTheTrajectory) {
  PathTrajectoryOptions walk;  // handheld, sway and bob, corners, static start and end
  walk.duration_s = 60.0;
  const PathTrajectory trajectory(walk);
  const ImuNoiseOptions options = noise_free();
  ImuSimulator simulator(options, 7);
  const std::vector<ImuTruthSample> samples = simulate_imu(trajectory, simulator);
  ASSERT_EQ(samples.size(), 12001u);

  const KinematicState start = trajectory.at(0.0);
  NavState nav;
  nav.q = Eigen::Quaterniond(start.R);
  nav.v = start.v;
  nav.p = start.p;
  const double step = 2.0 * simulator.interval();
  double worst_p = 0.0, worst_angle = 0.0;
  for (size_t k = 0; k + 2 < samples.size(); k += 2) {
    // Biases are constant without noise, and the truth says what they are.
    EXPECT_EQ(samples[k].gyro_bias, options.initial_gyro_bias);
    EXPECT_EQ(samples[k].accel_bias, options.initial_accel_bias);
    nav = rk4_step(nav, samples[k].sample, samples[k + 1].sample, samples[k + 2].sample,
                   samples[k].gyro_bias, samples[k].accel_bias, step, options.gravity_mps2);
    const KinematicState truth = trajectory.at(static_cast<double>(k + 2) / options.rate_hz);
    worst_p = std::max(worst_p, (nav.p - truth.p).norm());
    worst_angle =
        std::max(worst_angle, so3::log(truth.R.transpose() * nav.q.toRotationMatrix()).norm());
  }
  const KinematicState end = trajectory.at(60.0);
  EXPECT_LT((nav.p - end.p).norm(), 0.03);
  EXPECT_LT(worst_p, 0.03);
  EXPECT_LT(worst_angle * 180.0 / kPi, 0.01);
  EXPECT_LT(nav.v.norm(), 0.01);  // it stopped, and so did the integration
  char text[96];
  std::snprintf(text, sizeof(text), "%.2e m, %.2e deg", worst_p, worst_angle * 180.0 / kPi);
  RecordProperty("worst_position_attitude_error", text);
}

TEST(ImuSimulator, NoiseFreeMeasurementIsSpecificForceAndRate) {
  KinematicState x;
  x.R = so3::exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  x.a = Eigen::Vector3d(1.0, 2.0, 3.0);
  x.omega = Eigen::Vector3d(0.01, 0.02, -0.03);
  ImuNoiseOptions options = noise_free();
  options.initial_gyro_bias.setZero();
  options.initial_accel_bias.setZero();
  ImuSimulator simulator(options, 1);
  const ImuTruthSample s = simulator.measure(x);
  EXPECT_TRUE(s.sample.gyro.isApprox(x.omega, 1e-15));
  EXPECT_TRUE(
      s.sample.accel.isApprox(x.R.transpose() * Eigen::Vector3d(1.0, 2.0, 3.0 + 9.81), 1e-15));
  // Level and at rest: the accelerometer reads +g up.
  EXPECT_TRUE(specific_force(KinematicState{}, 9.81).isApprox(Eigen::Vector3d(0, 0, 9.81)));
}

TEST(ImuSimulator, TimestampsAreStartPlusT) {
  const Time start = Time::from_week_tow(2200, 345600.25);
  PathTrajectoryOptions still;
  still.style = MotionStyle::stationary;
  still.duration_s = 2.0;
  const PathTrajectory trajectory(still);
  ImuSimulator simulator(ImuNoiseOptions{}, 3, start);
  const auto samples = simulate_imu(trajectory, simulator);
  ASSERT_EQ(samples.size(), 401u);
  for (size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(diff_ns(samples[k].sample.t, start), static_cast<int64_t>(k) * 5000000);
  }
}

class ImuNoiseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    PathTrajectoryOptions still;
    still.style = MotionStyle::stationary;
    still.duration_s = 100.0;
    trajectory_ = std::make_unique<PathTrajectory>(still);
    ImuSimulator simulator(options_, 42);
    samples_ = simulate_imu(*trajectory_, simulator);
  }

  // Standard deviation over all samples and axes of f(k), with its mean per axis removed.
  template <class F>
  double spread(size_t count, const F& f) const {
    double sum = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      double mean = 0.0, square = 0.0;
      for (size_t k = 0; k < count; ++k) mean += f(k)(axis);
      mean /= static_cast<double>(count);
      for (size_t k = 0; k < count; ++k) square += std::pow(f(k)(axis) - mean, 2);
      sum += square / static_cast<double>(count - 1);
    }
    return std::sqrt(sum / 3.0);
  }

  ImuNoiseOptions options_;  // defaults: noise on
  std::unique_ptr<PathTrajectory> trajectory_;
  std::vector<ImuTruthSample> samples_;
};

TEST_F(ImuNoiseTest, WhiteNoiseHasTheConfiguredSpread) {
  ASSERT_EQ(samples_.size(), 20001u);
  const double root_rate = std::sqrt(static_cast<double>(options_.rate_hz));  // 1 / sqrt(dt)
  const KinematicState rest = trajectory_->at(0.0);
  const Eigen::Vector3d f = specific_force(rest, options_.gravity_mps2);
  const double gyro = spread(samples_.size(), [&](size_t k) -> Eigen::Vector3d {
    return samples_[k].sample.gyro - samples_[k].gyro_bias;
  });
  const double accel = spread(samples_.size(), [&](size_t k) -> Eigen::Vector3d {
    return samples_[k].sample.accel - f - samples_[k].accel_bias;
  });
  EXPECT_NEAR(gyro / (options_.gyro_noise * root_rate), 1.0, 0.1);
  EXPECT_NEAR(accel / (options_.accel_noise * root_rate), 1.0, 0.1);
  // Zero mean: what remains after removing the bias truth is white noise only.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& s : samples_) mean += s.sample.gyro - s.gyro_bias;
  mean /= static_cast<double>(samples_.size());
  EXPECT_LT(mean.cwiseAbs().maxCoeff(),
            5.0 * options_.gyro_noise * root_rate / std::sqrt(samples_.size()));
}

TEST_F(ImuNoiseTest, BiasRandomWalkHasTheConfiguredSpread) {
  const double root_dt = std::sqrt(1.0 / options_.rate_hz);
  const size_t n = samples_.size() - 1;
  const double gyro = spread(n, [&](size_t k) -> Eigen::Vector3d {
    return samples_[k + 1].gyro_bias - samples_[k].gyro_bias;
  });
  const double accel = spread(n, [&](size_t k) -> Eigen::Vector3d {
    return samples_[k + 1].accel_bias - samples_[k].accel_bias;
  });
  EXPECT_NEAR(gyro / (options_.gyro_bias_walk * root_dt), 1.0, 0.1);
  EXPECT_NEAR(accel / (options_.accel_bias_walk * root_dt), 1.0, 0.1);
  // It starts at the configured initial bias.
  EXPECT_EQ(samples_.front().gyro_bias, options_.initial_gyro_bias);
  EXPECT_EQ(samples_.front().accel_bias, options_.initial_accel_bias);
}

TEST(ImuSimulator, SameSeedSameSamplesOtherSeedOthers) {
  PathTrajectoryOptions walk;
  walk.duration_s = 10.0;
  const PathTrajectory trajectory(walk);
  ImuSimulator a(ImuNoiseOptions{}, 11), b(ImuNoiseOptions{}, 11), c(ImuNoiseOptions{}, 12);
  const auto sa = simulate_imu(trajectory, a), sb = simulate_imu(trajectory, b),
             sc = simulate_imu(trajectory, c);
  ASSERT_EQ(sa.size(), sb.size());
  bool differs = false;
  for (size_t k = 0; k < sa.size(); ++k) {
    EXPECT_EQ(sa[k].sample.gyro, sb[k].sample.gyro);
    EXPECT_EQ(sa[k].sample.accel, sb[k].sample.accel);
    EXPECT_EQ(sa[k].accel_bias, sb[k].accel_bias);
    differs = differs || sa[k].sample.gyro != sc[k].sample.gyro;
  }
  EXPECT_TRUE(differs);
}

TEST(ImuSimulator, RejectsBadOptionsAndTimeGoingBack) {
  ImuNoiseOptions bad;
  bad.rate_hz = 0;
  EXPECT_THROW(ImuSimulator(bad, 1), Error);
  bad = ImuNoiseOptions{};
  bad.accel_noise = -1.0;
  EXPECT_THROW(ImuSimulator(bad, 1), Error);
  ImuSimulator simulator(ImuNoiseOptions{}, 1);
  KinematicState x;
  x.t = 1.0;
  simulator.measure(x);
  x.t = 0.5;
  EXPECT_THROW(simulator.measure(x), Error);
}

TEST(ImuSimulator, OptionsBindToYaml) {
  const ImuNoiseOptions defaults;
  EXPECT_EQ(defaults.rate_hz, 200);
  EXPECT_DOUBLE_EQ(defaults.gyro_noise, 2.4e-4);
  EXPECT_DOUBLE_EQ(defaults.accel_noise, 2.0e-3);
  EXPECT_DOUBLE_EQ(defaults.gyro_bias_walk, 1e-5);
  EXPECT_DOUBLE_EQ(defaults.accel_bias_walk, 2e-4);
  EXPECT_DOUBLE_EQ(defaults.gravity_mps2, 9.81);
  EXPECT_TRUE(defaults.enable_noise);
  const Config config = Config::from_string(R"(
imu:
  rate_hz: 400
  gyro_noise: 1.0e-3
  accel_noise: 1.0e-2
  gyro_bias_walk: 2.0e-5
  accel_bias_walk: 3.0e-4
  initial_gyro_bias: [0.01, 0.02, 0.03]
  initial_accel_bias: [0.1, 0.2, 0.3]
  gravity_mps2: 9.80665
  enable_noise: false
)",
                                            "sim.yaml");
  const auto o = config.get<ImuNoiseOptions>("imu");
  EXPECT_EQ(o.rate_hz, 400);
  EXPECT_DOUBLE_EQ(o.gyro_noise, 1e-3);
  EXPECT_DOUBLE_EQ(o.accel_bias_walk, 3e-4);
  EXPECT_EQ(o.initial_gyro_bias, Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(o.initial_accel_bias, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_DOUBLE_EQ(o.gravity_mps2, 9.80665);
  EXPECT_FALSE(o.enable_noise);
  EXPECT_THROW(Config::from_string("imu: {gyro_nosie: 1}\n", "s.yaml").get<ImuNoiseOptions>("imu"),
               Error);
}

}  // namespace
}  // namespace livgo::sim
