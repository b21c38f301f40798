#include "estimator/fusion/lever_arm_calibration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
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

namespace {
// One GNSS velocity against the LIVO series interpolated to its time: b = A (lever, tau), and
// the instrument Z of A.
struct FitRow {
  double t_s = 0.0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 4> A = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> Z = Eigen::Matrix<double, 3, 4>::Zero();
};
}  // namespace

int LeverArmCalibration::add(const std::vector<LeverArmLivoSample>& livo,
                             const std::vector<VelocitySample>& gnss, double from_s, double to_s) {
  if (livo.size() < 2 || gnss.empty() || !increasing(livo) || !increasing(gnss)) return 0;
  std::vector<FitRow> rows;
  rows.reserve(gnss.size());
  size_t k = 0;  // livo[k].t_s <= t < livo[k + 1].t_s
  for (const VelocitySample& s : gnss) {
    if (s.t_s < livo.front().t_s || s.t_s > livo.back().t_s) continue;
    while (k + 2 < livo.size() && livo[k + 1].t_s <= s.t_s) ++k;
    const LeverArmLivoSample& l0 = livo[k];
    const LeverArmLivoSample& l1 = livo[k + 1];
    const double span = l1.t_s - l0.t_s;
    const double a = span > 0.0 ? (s.t_s - l0.t_s) / span : 0.0;
    FitRow row;
    row.t_s = s.t_s;
    row.b = s.velocity_mps - ((1.0 - a) * l0.imu_velocity_enu + a * l1.imu_velocity_enu);
    row.A.leftCols<3>() = (1.0 - a) * l0.rate_matrix_enu + a * l1.rate_matrix_enu;
    // The acceleration: what a residual time offset tau adds (v(t + tau) - v(t)).
    if (span > 0.0) row.A.col(3) = (l1.imu_velocity_enu - l0.imu_velocity_enu) / span;
    row.Z = row.A;
    row.Z.leftCols<3>() = (1.0 - a) * l0.instrument_matrix_enu + a * l1.instrument_matrix_enu;
    rows.push_back(row);
  }
  // High-passed over the GNSS samples, the model being linear: the drift of the IMU's
  // integrated velocity goes, and the gaps of the GNSS series (epochs without a solution) move
  // the window's centre for both sides alike (filtered apart, an accelerating car's GNSS
  // series lost 0.5 m/s against the LIVO's across a one-sided gap of a second).
  rows = subtract_moving_mean(rows, options_.high_pass_half_window_s, &FitRow::b, &FitRow::A,
                              &FitRow::Z);
  int added = 0;
  for (const FitRow& row : rows) {
    if (!(row.t_s > from_s && row.t_s <= to_s)) continue;
    AtA_ += row.A.transpose() * row.A;
    Atb_ += row.A.transpose() * row.b;
    ZtA_ += row.Z.transpose() * row.A;
    ZtZ_ += row.Z.transpose() * row.Z;
    Ztb_ += row.Z.transpose() * row.b;
    btb_ += row.b.squaredNorm();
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
  // Residual variance per component from a least-squares fit without the prior (what the
  // data say; where the instrument is weak its own solution is noise over noise), then the
  // prior's information in the same units. A direction no turn observed has no information:
  // a whisker of regularisation keeps the free fit defined there without moving the observed
  // directions.
  const Matrix4 regularised = AtA_ + 1e-9 * (AtA_.trace() + 1.0) * Matrix4::Identity();
  const Vector4 free = regularised.ldlt().solve(Atb_);
  const double free_ss = btb_ - 2.0 * free.dot(Atb_) + free.dot(AtA_ * free);
  double variance = std::max(free_ss, 0.0) / std::max(1, 3 * samples_ - 4);  // four unknowns
  variance = std::max(variance, 1e-8);  // (0.1 mm/s)^2: a noiseless fixture stays solvable
  Vector4 prior_info, prior_mean;
  prior_info << Eigen::Vector3d::Constant(1.0 / (options_.prior_sigma_m * options_.prior_sigma_m)),
      1.0 / (options_.time_offset_sigma_s * options_.time_offset_sigma_s);
  prior_mean << guess, 0.0;
  // The prior as rows that are their own instrument: x = H^-1 (Z'b / var + P x0) with
  // H = Z'A / var + P, and its covariance H^-1 (Z'Z / var + P) H^-T.
  const Matrix4 P = prior_info.asDiagonal();
  const Matrix4 H = ZtA_ / variance + P;
  const Vector4 rhs = Ztb_ / variance + prior_info.cwiseProduct(prior_mean);
  const Eigen::FullPivLU<Matrix4> solver(H);
  if (!solver.isInvertible()) {
    e.reason = "normal equations not solvable";
    return e;
  }
  const Vector4 x = solver.solve(rhs);
  const Matrix4 H_inverse = solver.inverse();
  const Matrix4 covariance = H_inverse * (ZtZ_ / variance + P) * H_inverse.transpose();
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
