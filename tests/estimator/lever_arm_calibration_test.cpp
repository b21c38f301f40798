// The lever arm from Doppler velocities against the IMU's own velocity changes
// (LeverArmCalibration): a body that yaws and rolls while it moves, its IMU velocity drifting
// slowly, GNSS velocities of an antenna 0.5 m away with Doppler-grade noise.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "core/lie.hpp"
#include "estimator/fusion/lever_arm_calibration.hpp"

namespace livgo::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Motion {
  std::vector<LeverArmLivoSample> livo;  // 10 Hz
  std::vector<VelocitySample> gnss;      // 10 Hz, 50 ms after the LIVO samples
};

// Body rate (rad/s) at t: always yawing back and forth (turns of 6 s); rolling too when `roll`.
Eigen::Vector3d body_rate(double t, bool roll) {
  return Eigen::Vector3d(roll ? 0.4 * std::sin(0.9 * t) : 0.0, 0.0, 0.3 * std::sin(2.0 * kPi * t / 12.0));
}

// `gnss_late_ms`: each GNSS velocity is the motion's that many milliseconds after its tag (the
// time offset in use that far off). `gyro_noise`: white noise on the rate each LIVO sample's
// matrix is made of (rad/s per sample), and independent noise on its instrument's, unless
// `instrument_shares_noise` (then the instrument is the regressor itself: least squares).
Motion simulate(const Eigen::Vector3d& lever, bool roll, double noise_mps, std::mt19937& rng,
                int gnss_late_ms = 0, double gyro_noise = 0.0,
                bool instrument_shares_noise = false) {
  std::normal_distribution<double> n(0.0, 1.0);
  Motion m;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const double dt = 0.001;
  for (int k = 0; k <= 60000; ++k) {  // 60 s
    const double t = k * dt;
    const Eigen::Vector3d w = body_rate(t, roll);
    // Moving forward as a vehicle does (the velocity turns with the body), speed varying.
    const Eigen::Vector3d v = R * Eigen::Vector3d(10.0 + 2.0 * std::sin(0.3 * t), 0.0, 0.1 * std::sin(t));
    if (k % 100 == 0) {
      // The IMU's integrated velocity drifts (accelerometer bias and tilt), slowly.
      const Eigen::Vector3d drift(0.01 * t, -0.004 * t, 1e-4 * t * t);
      const Eigen::Vector3d w_read = w + gyro_noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
      const Eigen::Vector3d w_other =
          instrument_shares_noise ? w_read : w + gyro_noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
      m.livo.push_back({t, v + drift, R * hat(w_read), R * hat(w_other)});
    }
    if (k % 100 == 50 + gnss_late_ms) {
      const Eigen::Vector3d noise = noise_mps * Eigen::Vector3d(n(rng), n(rng), n(rng));
      m.gnss.push_back({t - gnss_late_ms * dt, v + R * w.cross(lever) + noise});
    }
    R = R * so3::exp(w * dt);
  }
  return m;
}

TEST(LeverArmCalibration, RecoversTheArmFromTurnsAndRolls) {
  std::mt19937 rng(31);
  const Eigen::Vector3d truth(0.1, 0.05, 0.35);
  const Motion m = simulate(truth, true, 0.02, rng);
  LeverArmCalibration c(LeverArmCalibrationOptions{});
  // In pieces, as the fusion adds them every few seconds: the same as all at once.
  int added = 0;
  for (double from = 0.0; from < 60.0; from += 10.0) added += c.add(m.livo, m.gnss, from, from + 10.0);
  EXPECT_GE(added, 490);  // 60 s less the 5 s high-pass margins
  const Eigen::Vector3d guess(0.1, 0.1, 0.4);  // the simulator's rounded guess
  const LeverArmEstimate e = c.estimate(guess);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_EQ(e.samples, added);
  std::cout << "lever arm " << e.lever_arm.transpose() << " sigma "
            << e.covariance.diagonal().cwiseSqrt().transpose() << "\n";
  EXPECT_LT((e.lever_arm - truth).norm(), 0.02) << e.lever_arm.transpose();
  for (int i = 0; i < 3; ++i) {
    // Fore-aft (x) trades with the time offset fitted alongside: in a vehicle's turn both move
    // the velocity across the body; only the speed changes tell them apart.
    const double sigma = std::sqrt(e.covariance(i, i));
    EXPECT_LT(sigma, i == 0 ? 0.03 : 0.005) << "axis " << i;
    EXPECT_LT(std::abs(e.lever_arm[i] - truth[i]), 4.0 * sigma + 1e-3) << "axis " << i;
  }
  EXPECT_NEAR(e.rms_mps, 0.02, 0.01);
}

TEST(LeverArmCalibration, ATimeOffsetErrorIsFittedNotTakenForAnArm) {
  // GNSS 8 ms later than the offset in use says (as if the offset were 8 ms off): the lateral
  // velocity it adds in the turns is fitted as the time error, and the arm stays right.
  std::mt19937 rng(34);
  const Eigen::Vector3d truth(-0.5, 0.0, 0.45);
  const Motion m = simulate(truth, true, 0.02, rng, 8);
  LeverArmCalibration c(LeverArmCalibrationOptions{});
  c.add(m.livo, m.gnss, -1.0, 61.0);
  const LeverArmEstimate e = c.estimate(Eigen::Vector3d(-0.5, 0.0, 0.5));
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_LT((e.lever_arm - truth).norm(), 0.04) << e.lever_arm.transpose();
  EXPECT_LT(std::abs(e.lever_arm.x() - truth.x()), 3.0 * std::sqrt(e.covariance(0, 0)));
  EXPECT_NEAR(e.time_offset_residual_s, 0.008, 0.004);
  // Without the time column (a prior that pins it at zero) the same data move the arm.
  LeverArmCalibrationOptions pinned;
  pinned.time_offset_sigma_s = 1e-9;
  LeverArmCalibration p(pinned);
  p.add(m.livo, m.gnss, -1.0, 61.0);
  EXPECT_GT((p.estimate(Eigen::Vector3d(-0.5, 0.0, 0.5)).lever_arm - truth).norm(), 0.05);
}

TEST(LeverArmCalibration, AnAxisNoTurnObservesStaysAtTheGuess) {
  // Yaw only (a car on flat ground): the vertical arm makes no velocity, so it keeps the
  // rig's guess and a sigma near the prior's; the horizontal arm is found.
  std::mt19937 rng(32);
  const Eigen::Vector3d truth(-0.5, 0.0, 0.45);
  const Motion m = simulate(truth, false, 0.02, rng);
  LeverArmCalibration c(LeverArmCalibrationOptions{});
  c.add(m.livo, m.gnss, -1.0, 61.0);
  const Eigen::Vector3d guess(-0.4, 0.1, 0.5);
  const LeverArmEstimate e = c.estimate(guess);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_LT((e.lever_arm.head<2>() - truth.head<2>()).norm(), 0.01) << e.lever_arm.transpose();
  EXPECT_NEAR(e.lever_arm.z(), guess.z(), 1e-3);
  EXPECT_GT(std::sqrt(e.covariance(2, 2)), 0.09);  // the prior's 0.1
}

TEST(LeverArmCalibration, GapsInTheGnssDoNotBiasTheFit) {
  // GNSS velocities missing for 1.5 s of every 7 s (epochs without a solution) while the
  // speed changes by up to 0.6 m/s^2: the rows are high-passed over the GNSS samples, so a
  // gap moves the window's centre for the GNSS and the LIVO side alike.
  std::mt19937 rng(35);
  const Eigen::Vector3d truth(-0.5, 0.0, 0.45);
  Motion m = simulate(truth, true, 0.02, rng);
  std::vector<VelocitySample> kept;
  for (const VelocitySample& g : m.gnss)
    if (std::fmod(g.t_s, 7.0) >= 1.5) kept.push_back(g);
  LeverArmCalibration c(LeverArmCalibrationOptions{});
  EXPECT_GT(c.add(m.livo, kept, -1.0, 61.0), 300);
  const LeverArmEstimate e = c.estimate(Eigen::Vector3d(-0.5, 0.0, 0.5));
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_LT((e.lever_arm - truth).norm(), 0.03) << e.lever_arm.transpose();
  EXPECT_NEAR(e.rms_mps, 0.02, 0.005);  // the Doppler noise, nothing of the gaps
}

TEST(LeverArmCalibration, TheGyroNoiseDoesNotDrawAnUnturnedAxisToZero) {
  // A car (yaw only) whose rate matrices carry 10 mrad/s of gyro noise per sample: in roll
  // and pitch that is all they have, so least squares reads the vertical arm as making no
  // velocity and draws it from the guess toward zero, run after run; with the instrument
  // (other gyro samples, independent noise) it scatters about the guess, and its sigma says
  // it is not observed. Means over eight runs.
  const Eigen::Vector3d truth(-0.5, 0.0, 0.45), guess(-0.45, 0.0, 0.5);
  const int runs = 8;
  double iv_x = 0.0, iv_z = 0.0, ls_z = 0.0;
  for (int run = 0; run < runs; ++run) {
    std::mt19937 rng(40 + run);
    const Motion independent = simulate(truth, false, 0.02, rng, 0, 0.01);
    LeverArmCalibration iv(LeverArmCalibrationOptions{});
    iv.add(independent.livo, independent.gnss, -1.0, 61.0);
    const LeverArmEstimate e = iv.estimate(guess);
    ASSERT_TRUE(e.ok) << e.reason;
    EXPECT_GT(std::sqrt(e.covariance(2, 2)), 0.09);  // the prior's 0.1 or more
    iv_x += e.lever_arm.x() / runs;
    iv_z += e.lever_arm.z() / runs;
    std::mt19937 rng2(40 + run);
    const Motion shared = simulate(truth, false, 0.02, rng2, 0, 0.01, true);
    LeverArmCalibration ls(LeverArmCalibrationOptions{});
    ls.add(shared.livo, shared.gnss, -1.0, 61.0);
    ls_z += ls.estimate(guess).lever_arm.z() / runs;
  }
  EXPECT_NEAR(iv_x, truth.x(), 0.03);  // 2 cm per run, along the ridge with the time offset
  EXPECT_NEAR(iv_z, guess.z(), 0.05);
  EXPECT_LT(ls_z, guess.z() - 0.15);
}

TEST(LeverArmCalibration, RefusesTooLittleOrDisorderedInput) {
  std::mt19937 rng(33);
  Motion m = simulate(Eigen::Vector3d(0, 0, 0.3), true, 0.02, rng);
  LeverArmCalibration c(LeverArmCalibrationOptions{});
  EXPECT_EQ(c.add({}, m.gnss, 0.0, 60.0), 0);
  EXPECT_EQ(c.add(m.livo, {}, 0.0, 60.0), 0);
  std::swap(m.gnss[10], m.gnss[11]);
  EXPECT_EQ(c.add(m.livo, m.gnss, 0.0, 60.0), 0);
  const LeverArmEstimate e = c.estimate(Eigen::Vector3d(0, 0, 0.3));
  EXPECT_FALSE(e.ok);
  EXPECT_FALSE(e.reason.empty());
  EXPECT_EQ(e.lever_arm, Eigen::Vector3d(0, 0, 0.3));  // the guess, untouched
}

}  // namespace
}  // namespace livgo::fusion
