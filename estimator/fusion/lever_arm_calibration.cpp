#include "estimator/fusion/lever_arm_calibration.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "estimator/fusion/time_series.hpp"

namespace livgo::fusion {

void LeverArmCalibrationOptions::bind(ConfigSection& s) {
  s.field("enable", enable, "estimate the lever arm from Doppler velocities in turns (reported)");
  s.field("high_pass_half_window_s", high_pass_half_window_s,
          "both velocity series minus their moving average over +- this, s");
  s.field("prior_sigma_m", prior_sigma_m, "prior around the rig's guess, m per axis");
  s.field("apply", apply, "use the estimate in the updates once its sigmas are small enough");
  s.field("apply_max_sigma_m", apply_max_sigma_m,
          "an axis of the estimate is used when its sigma is below this, m");
  s.field("time_offset_sigma_s", time_offset_sigma_s,
          "prior of the residual time offset fitted alongside, s");
}

int LeverArmCalibration::add(const std::vector<LeverArmLivoSample>& livo,
                             const std::vector<VelocitySample>& gnss, double from_s, double to_s) {
  if (livo.size() < 2 || gnss.empty() || !increasing(livo) || !increasing(gnss)) return 0;
  const double w = options_.high_pass_half_window_s;
  // Velocity and rate matrix alike: the model is linear.
  const std::vector<LeverArmLivoSample> l = subtract_moving_mean(
      livo, w, &LeverArmLivoSample::imu_velocity_enu, &LeverArmLivoSample::rate_matrix_enu);
  const std::vector<VelocitySample> g = high_pass(gnss, w);
  if (l.size() < 2) return 0;
  int added = 0;
  size_t k = 0;  // l[k].t_s <= t < l[k + 1].t_s
  for (const VelocitySample& s : g) {
    if (!(s.t_s > from_s && s.t_s <= to_s)) continue;
    if (s.t_s < l.front().t_s || s.t_s > l.back().t_s) continue;
    while (k + 2 < l.size() && l[k + 1].t_s <= s.t_s) ++k;
    const double span = l[k + 1].t_s - l[k].t_s;
    const double a = span > 0.0 ? (s.t_s - l[k].t_s) / span : 0.0;
    const Eigen::Vector3d v = (1.0 - a) * l[k].imu_velocity_enu + a * l[k + 1].imu_velocity_enu;
    Eigen::Matrix<double, 3, 4> A;
    A.leftCols<3>() = (1.0 - a) * l[k].rate_matrix_enu + a * l[k + 1].rate_matrix_enu;
    // The acceleration: what a residual time offset tau adds (v(t + tau) - v(t)).
    A.col(3) = span > 0.0 ? Eigen::Vector3d((l[k + 1].imu_velocity_enu - l[k].imu_velocity_enu) / span)
                          : Eigen::Vector3d::Zero();
    const Eigen::Vector3d b = s.velocity_mps - v;  // = A * (lever, tau) + noise
    AtA_ += A.transpose() * A;
    Atb_ += A.transpose() * b;
    btb_ += b.squaredNorm();
    ++samples_;
    ++added;
  }
  return added;
}

LeverArmEstimate LeverArmCalibration::estimate(const Eigen::Vector3d& guess) const {
  LeverArmEstimate e;
  e.samples = samples_;
  e.lever_arm = guess;
  if (samples_ < 10) {
    e.reason = "fewer than 10 GNSS velocities with a full high-pass window";
    return e;
  }
  // Residual variance per component from a fit without the prior (what the data say), then
  // the prior's information in the same units. A direction no turn observed has no
  // information: a whisker of regularisation keeps the free fit defined there without moving
  // the observed directions.
  const Matrix4 regularised = AtA_ + 1e-9 * (AtA_.trace() + 1.0) * Matrix4::Identity();
  const Vector4 free = regularised.ldlt().solve(Atb_);
  const double free_ss = btb_ - 2.0 * free.dot(Atb_) + free.dot(AtA_ * free);
  double variance = std::max(free_ss, 0.0) / std::max(1, 3 * samples_ - 4);  // four unknowns
  variance = std::max(variance, 1e-8);  // (0.1 mm/s)^2: a noiseless fixture stays solvable
  Vector4 prior_info, prior_mean;
  prior_info << Eigen::Vector3d::Constant(1.0 / (options_.prior_sigma_m * options_.prior_sigma_m)),
      1.0 / (options_.time_offset_sigma_s * options_.time_offset_sigma_s);
  prior_mean << guess, 0.0;
  const Matrix4 information = AtA_ / variance + Matrix4(prior_info.asDiagonal());
  const Vector4 rhs = Atb_ / variance + prior_info.cwiseProduct(prior_mean);
  const Eigen::LDLT<Matrix4> solver(information);
  if (solver.info() != Eigen::Success) {
    e.reason = "normal equations not solvable";
    return e;
  }
  const Vector4 x = solver.solve(rhs);
  const Matrix4 covariance = solver.solve(Matrix4::Identity());
  e.lever_arm = x.head<3>();
  e.covariance = covariance.topLeftCorner<3, 3>();
  e.time_offset_residual_s = x[3];
  e.time_offset_residual_sigma_s = std::sqrt(std::max(covariance(3, 3), 0.0));
  const double ss = btb_ - 2.0 * x.dot(Atb_) + x.dot(AtA_ * x);
  e.rms_mps = std::sqrt(std::max(ss, 0.0) / (3.0 * samples_));
  e.ok = e.lever_arm.allFinite() && e.covariance.allFinite();
  if (!e.ok) e.reason = "non-finite solution";
  return e;
}

}  // namespace livgo::fusion
