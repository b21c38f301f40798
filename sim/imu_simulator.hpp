#pragma once
// IMU measurements from ground-truth motion: exact specific force and body rate, plus biases
// that random-walk and white noise, both discretised at the sampling interval.
//
//   gyro  = omega + b_g + n_g          b_g(k) = b_g(k-1) + gyro_bias_walk sqrt(dt) N(0, 1)
//   accel = R^T (a - g_W) + b_a + n_a  n = noise density / sqrt(1 / rate_hz) N(0, 1)
//
// with g_W = (0, 0, -gravity) in the ENU world frame. dt of the random walk is the time elapsed
// since the previous sample; the white noise uses the nominal interval 1 / rate_hz.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "core/config.hpp"
#include "core/imu.hpp"
#include "core/time.hpp"
#include "sim/trajectory.hpp"

namespace livgo::sim {

struct ImuNoiseOptions {
  int rate_hz = 200;
  double gyro_noise = 2.4e-4;                                // rad/s/sqrt(Hz)
  double accel_noise = 2.0e-3;                               // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 1.0e-5;                            // rad/s^2/sqrt(Hz)
  double accel_bias_walk = 2.0e-4;                           // m/s^3/sqrt(Hz)
  Eigen::Vector3d initial_gyro_bias{0.002, -0.001, 0.0015};  // rad/s
  Eigen::Vector3d initial_accel_bias{0.03, -0.02, 0.05};     // m/s^2
  double gravity_mps2 = 9.81;
  // Off: no white noise and no random walk; the initial biases still apply (set them to zero
  // for ideal measurements).
  bool enable_noise = true;

  void bind(ConfigSection& s);
};

// A measurement and the biases it contains: the scenario's truth for the estimator.
struct ImuTruthSample {
  ImuSample sample;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

// Noise-free, bias-free specific force R^T (a - g_W), g_W = (0, 0, -gravity).
Eigen::Vector3d specific_force(const KinematicState& state, double gravity_mps2);

class ImuSimulator {
 public:
  // Throws Error on a non-positive rate or negative noise parameters. Sample times are
  // start + state.t.
  ImuSimulator(const ImuNoiseOptions& options, std::mt19937_64::result_type seed,
               Time start = Time());

  // States must come in non-decreasing time order (the bias walk moves forward only).
  ImuTruthSample measure(const KinematicState& state);

  double interval() const { return 1.0 / options_.rate_hz; }
  const ImuNoiseOptions& options() const { return options_; }

 private:
  Eigen::Vector3d gaussian();

  ImuNoiseOptions options_;
  Time start_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  bool first_ = true;
  double last_t_ = 0.0;
};

// One sample every interval() from t = 0 to the trajectory's end, through `simulator`.
std::vector<ImuTruthSample> simulate_imu(const Trajectory& trajectory, ImuSimulator& simulator);

}  // namespace livgo::sim
