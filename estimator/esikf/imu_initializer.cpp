#include "estimator/esikf/imu_initializer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace livgo::esikf {

void ImuInitOptions::bind(ConfigSection& s) {
  s.field("window_s", window_s, "IMU time collected before initialising, s");
  s.field("min_static_s", min_static_s, "shortest static prefix of a moving window used, s");
  s.field("gravity_mps2", gravity_mps2, "local gravity magnitude");
  s.field("static_gyro_std_radps", static_gyro_std_radps, "static when the gyro spread is below");
  s.field("static_accel_std_mps2", static_accel_std_mps2,
          "static when the accelerometer spread is below");
  s.field("static_noise_multiple", static_noise_multiple,
          "static also when both spreads are within this multiple of the rig's white noise");
  s.field("attitude_sigma_rad", attitude_sigma_rad, "roll/pitch prior after a static start");
  s.field("moving_attitude_sigma_rad", moving_attitude_sigma_rad,
          "roll/pitch prior after a moving start");
  s.field("yaw_sigma_rad", yaw_sigma_rad, "yaw prior (the first pose defines G's yaw)");
  s.field("moving_velocity_sigma_mps", moving_velocity_sigma_mps, "velocity prior, moving start");
  s.field("static_velocity_sigma_mps", static_velocity_sigma_mps, "velocity prior, static start");
  s.field("static_gyro_bias_sigma_radps", static_gyro_bias_sigma_radps,
          "gyro bias prior after a static start (measured there)");
  s.field("static_gravity_sigma_rad", static_gravity_sigma_rad,
          "gravity direction prior after a static start (defines G)");
  s.field("gyro_bias_sigma_radps", gyro_bias_sigma_radps, "gyro bias prior, moving start");
  s.field("gravity_sigma_rad", gravity_sigma_rad, "gravity direction prior, moving start");
  s.field("accel_bias_sigma_mps2", accel_bias_sigma_mps2);
  s.field("clock_bias_sigma_m", clock_bias_sigma_m);
  s.field("clock_drift_sigma_mps", clock_drift_sigma_mps);
  s.field("exposure_sigma", exposure_sigma);
}

std::optional<ImuInitResult> ImuInitializer::add(const ImuSample& sample) {
  if (!sample.gyro.allFinite() || !sample.accel.allFinite()) return std::nullopt;
  if (!samples_.empty() && !(samples_.back().t < sample.t)) return std::nullopt;
  samples_.push_back(sample);
  if (samples_.size() < 10 || diff_seconds(samples_.back().t, samples_.front().t) < options_.window_s) {
    return std::nullopt;
  }
  ImuInitResult result = initialise(samples_.size());
  // Moving window: halve it while a prefix is still long enough, and take the first static
  // one (a static start measures gyro bias and gravity; a moving one can only guess them).
  for (size_t count = samples_.size() / 2; !result.static_start && count >= 10; count /= 2) {
    if (diff_seconds(samples_[count - 1].t, samples_.front().t) < options_.min_static_s) break;
    ImuInitResult prefix = initialise(count);
    if (!prefix.static_start) continue;
    prefix.later_samples.assign(samples_.begin() + static_cast<std::ptrdiff_t>(count),
                                samples_.end());
    result = std::move(prefix);
  }
  samples_.clear();
  return result;
}

ImuInitResult ImuInitializer::initialise(size_t count) const {
  const double n = static_cast<double>(count);
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero(), accel_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < count; ++i) {
    gyro_mean += samples_[i].gyro / n;
    accel_mean += samples_[i].accel / n;
  }
  double gyro_var = 0.0, accel_var = 0.0;
  for (size_t i = 0; i < count; ++i) {
    gyro_var += (samples_[i].gyro - gyro_mean).squaredNorm() / n;
    accel_var += (samples_[i].accel - accel_mean).squaredNorm() / n;
  }
  const double gyro_std = std::sqrt(gyro_var), accel_std = std::sqrt(accel_var);
  // The spread white noise alone gives at rest: density x sqrt(rate) per axis, three axes.
  const double span_s = diff_seconds(samples_[count - 1].t, samples_[0].t);
  const double rate_hz = span_s > 0.0 ? (n - 1.0) / span_s : 0.0;
  const double at_rest = options_.static_noise_multiple * std::sqrt(3.0 * rate_hz);
  const double gyro_limit =
      std::max(options_.static_gyro_std_radps, at_rest * noise_.gyro_radps_per_sqrt_hz);
  const double accel_limit =
      std::max(options_.static_accel_std_mps2, at_rest * noise_.accel_mps2_per_sqrt_hz);

  ImuInitResult r;
  r.static_start = gyro_std < gyro_limit && accel_std < accel_limit;
  State& x = r.state;
  x.t = samples_[count - 1].t;
  r.sample_at_state = samples_[count - 1];
  // The specific force at rest points up: rotate it onto +z (no yaw: G's yaw is the body's).
  x.R = Eigen::Quaterniond::FromTwoVectors(accel_mean, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  x.gravity = Eigen::Vector3d(0.0, 0.0, -options_.gravity_mps2);
  x.gyro_bias = r.static_start ? gyro_mean : Eigen::Vector3d::Zero();

  Covariance& P = r.covariance;
  P.setZero();
  const double att = r.static_start ? options_.attitude_sigma_rad : options_.moving_attitude_sigma_rad;
  // Rotation error is in the body frame; roll/pitch uncertain, yaw fixed by convention. Body
  // axes are close enough to G's for the prior when level; otherwise the LiDAR settles it.
  Eigen::Matrix3d rot_cov_world = Eigen::Vector3d(att * att, att * att,
                                                  options_.yaw_sigma_rad * options_.yaw_sigma_rad)
                                      .asDiagonal();
  P.block<3, 3>(idx::rot, idx::rot) = x.R.transpose() * rot_cov_world * x.R;
  P.block<3, 3>(idx::pos, idx::pos) = Eigen::Matrix3d::Identity() * 1e-6;
  const double v = r.static_start ? options_.static_velocity_sigma_mps
                                  : options_.moving_velocity_sigma_mps;
  P.block<3, 3>(idx::vel, idx::vel) = Eigen::Matrix3d::Identity() * v * v;
  const double gyro_bias_sigma =
      r.static_start ? options_.static_gyro_bias_sigma_radps : options_.gyro_bias_sigma_radps;
  P.block<3, 3>(idx::gyro_bias, idx::gyro_bias) =
      Eigen::Matrix3d::Identity() * gyro_bias_sigma * gyro_bias_sigma;
  P.block<3, 3>(idx::accel_bias, idx::accel_bias) =
      Eigen::Matrix3d::Identity() * std::pow(options_.accel_bias_sigma_mps2, 2);
  const double gravity_sigma =
      r.static_start ? options_.static_gravity_sigma_rad : options_.gravity_sigma_rad;
  P.block<2, 2>(idx::gravity, idx::gravity) =
      Eigen::Matrix2d::Identity() * gravity_sigma * gravity_sigma;
  P(idx::exposure, idx::exposure) = std::pow(options_.exposure_sigma, 2);
  P.block<kNumClockSystems, kNumClockSystems>(idx::clock, idx::clock).diagonal().setConstant(
      std::pow(options_.clock_bias_sigma_m, 2));
  P(idx::drift, idx::drift) = std::pow(options_.clock_drift_sigma_mps, 2);
  // The map is built from this pose on: its offset from G is known as well as the position.
  P.block<3, 3>(idx::map_offset, idx::map_offset) = Eigen::Matrix3d::Identity() * 1e-6;

  std::ostringstream s;
  s.precision(4);
  s << (r.static_start ? "static" : "moving") << " start over " << count
    << " IMU samples (gyro spread " << gyro_std << " rad/s, accel spread " << accel_std
    << " m/s^2, |f| " << accel_mean.norm() << " m/s^2; static below " << gyro_limit << " / "
    << accel_limit << ")";
  if (r.static_start) s << ", gyro bias " << gyro_mean.transpose();
  r.summary = s.str();
  return r;
}

}  // namespace livgo::esikf
