#include "sim/imu_simulator.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace livgo::sim {

void ImuNoiseOptions::bind(ConfigSection& s) {
  s.field("rate_hz", rate_hz, "sample rate");
  s.field("gyro_noise", gyro_noise, "gyro white noise density, rad/s/sqrt(Hz)");
  s.field("accel_noise", accel_noise, "accelerometer white noise density, m/s^2/sqrt(Hz)");
  s.field("gyro_bias_walk", gyro_bias_walk, "gyro bias random walk, rad/s^2/sqrt(Hz)");
  s.field("accel_bias_walk", accel_bias_walk, "accelerometer bias random walk, m/s^3/sqrt(Hz)");
  s.field("initial_gyro_bias", initial_gyro_bias, "gyro bias at the start, rad/s");
  s.field("initial_accel_bias", initial_accel_bias, "accelerometer bias at the start, m/s^2");
  s.field("gravity_mps2", gravity_mps2, "gravity magnitude");
  s.field("enable_noise", enable_noise, "white noise and bias random walk on");
}

Eigen::Vector3d specific_force(const KinematicState& state, double gravity_mps2) {
  return state.R.transpose() * (state.a + Eigen::Vector3d(0.0, 0.0, gravity_mps2));
}

ImuSimulator::ImuSimulator(const ImuNoiseOptions& options, std::mt19937_64::result_type seed,
                           Time start)
    : options_(options),
      start_(start),
      rng_(seed),
      gyro_bias_(options.initial_gyro_bias),
      accel_bias_(options.initial_accel_bias) {
  if (options_.rate_hz <= 0) throw Error("imu option 'rate_hz': must be positive");
  const std::pair<const char*, double> non_negative[] = {
      {"gyro_noise", options_.gyro_noise},
      {"accel_noise", options_.accel_noise},
      {"gyro_bias_walk", options_.gyro_bias_walk},
      {"accel_bias_walk", options_.accel_bias_walk}};
  for (const auto& [key, value] : non_negative) {
    if (!(value >= 0.0)) throw Error(std::string("imu option '") + key + "': must not be negative");
  }
}

Eigen::Vector3d ImuSimulator::gaussian() {
  // Element by element in a fixed order, so a seed gives the same stream everywhere.
  const double x = normal_(rng_);
  const double y = normal_(rng_);
  const double z = normal_(rng_);
  return {x, y, z};
}

ImuTruthSample ImuSimulator::measure(const KinematicState& state) {
  if (!first_ && state.t < last_t_) {
    throw Error("ImuSimulator: samples must come in time order (t = " + std::to_string(state.t) +
                " after " + std::to_string(last_t_) + ")");
  }
  ImuTruthSample out;
  Eigen::Vector3d gyro_noise = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_noise = Eigen::Vector3d::Zero();
  if (options_.enable_noise) {
    if (!first_) {
      const double root_dt = std::sqrt(state.t - last_t_);
      gyro_bias_ += options_.gyro_bias_walk * root_dt * gaussian();
      accel_bias_ += options_.accel_bias_walk * root_dt * gaussian();
    }
    const double per_sample = std::sqrt(static_cast<double>(options_.rate_hz));  // 1/sqrt(dt)
    gyro_noise = options_.gyro_noise * per_sample * gaussian();
    accel_noise = options_.accel_noise * per_sample * gaussian();
  }
  first_ = false;
  last_t_ = state.t;
  out.sample.t = start_.add_seconds(state.t);
  out.sample.gyro = state.omega + gyro_bias_ + gyro_noise;
  out.sample.accel = specific_force(state, options_.gravity_mps2) + accel_bias_ + accel_noise;
  out.gyro_bias = gyro_bias_;
  out.accel_bias = accel_bias_;
  return out;
}

std::vector<ImuTruthSample> simulate_imu(const Trajectory& trajectory, ImuSimulator& simulator) {
  const double rate = simulator.options().rate_hz;
  // Sample k at k / rate exactly (no accumulated step), up to the end inclusive.
  const auto count = static_cast<long long>(std::floor(trajectory.duration() * rate + 1e-9)) + 1;
  std::vector<ImuTruthSample> out;
  out.reserve(static_cast<size_t>(count));
  for (long long k = 0; k < count; ++k) {
    out.push_back(simulator.measure(trajectory.at(static_cast<double>(k) / rate)));
  }
  return out;
}

}  // namespace livgo::sim
