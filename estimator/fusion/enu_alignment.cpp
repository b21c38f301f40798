#include "estimator/fusion/enu_alignment.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/lie.hpp"

namespace livgo::fusion {
namespace {

using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;

// Median of a chi-square with 3 degrees of freedom: the expected median of r^T C^-1 r.
constexpr double kChi2Median3 = 2.365974;

Eigen::Matrix3d rot_z(double yaw) { return so3::exp(Eigen::Vector3d(0.0, 0.0, yaw)); }

struct Fit {
  double yaw = 0.0;
  Eigen::Vector3d E_p_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
  Matrix7d normal = Matrix7d::Zero();  // at the final estimate, prior included
};

// Gauss-Newton over the kept samples from the estimate in `fit`. The first `np` parameters are
// free (4: the lever arm is held at its current value). The normal matrix is rebuilt at the
// final point so that the covariance belongs to the returned estimate.
void gauss_newton(const std::vector<AlignmentSample>& samples, const std::vector<bool>& keep,
                  const std::vector<Eigen::Matrix3d>& info, const Eigen::Matrix3d& tilt,
                  const Eigen::Vector3d& guess, double prior_weight, int np, int max_iterations,
                  Fit& fit) {
  bool converged = false;
  for (int it = 0;; ++it) {
    Matrix7d H = Matrix7d::Zero();
    Vector7d g = Vector7d::Zero();
    Eigen::Matrix<double, 3, 7> J;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d r =
          alignment_residual(samples[i], tilt, fit.yaw, fit.E_p_G, fit.lever, &J);
      H.noalias() += J.transpose() * info[i] * J;
      g.noalias() += J.transpose() * info[i] * r;
    }
    if (np == 7) {  // prior residual lever - guess, Jacobian identity
      H.bottomRightCorner<3, 3>() += prior_weight * Eigen::Matrix3d::Identity();
      g.tail<3>() += prior_weight * (fit.lever - guess);
    }
    fit.normal = H;
    if (converged || it >= max_iterations) return;
    const Eigen::VectorXd dx = H.topLeftCorner(np, np).ldlt().solve(-g.head(np));
    if (!dx.allFinite()) return;  // singular: left to the caller's finiteness check
    fit.yaw += dx[0];
    fit.E_p_G += dx.segment<3>(1);
    if (np == 7) fit.lever += dx.tail<3>();
    converged = dx.norm() < 1e-9;
  }
}

Eigen::Matrix3d tilt_correction_rotation(const Eigen::Vector2d& t) {
  return so3::exp(Eigen::Vector3d(t.x(), t.y(), 0.0));
}

// After the yaw fit: a small rotation d = (east, north) about the ENU origin and a shift of
// E_p_G, by weighted least squares on the fit's residuals r_i = E_p_r - (q_i + E_p_G) with
// q_i the rotated antenna: r_i - (d x q_i) - dp, so dr/dd = [q_i]x (its first two columns),
// dr/dp = -I; a prior d ~ N(0, sigma^2). Applied to `a` (E_R_G, E_p_G); two Gauss-Newton
// steps, the model being linear to mrad.
void estimate_tilt_correction(const std::vector<AlignmentSample>& samples,
                              const std::vector<bool>& keep,
                              const std::vector<Eigen::Matrix3d>& info, const Eigen::Vector3d& lever,
                              double sigma, AlignmentResult& a) {
  using Matrix5d = Eigen::Matrix<double, 5, 5>;
  using Vector5d = Eigen::Matrix<double, 5, 1>;
  const Eigen::Matrix3d base = a.E_R_G;  // Rz(yaw) tilt(gravity)
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  Matrix5d H = Matrix5d::Zero();
  for (int step = 0; step < 2; ++step) {
    H.setZero();
    Vector5d g = Vector5d::Zero();
    const Eigen::Matrix3d R = tilt_correction_rotation(d) * base;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d q = R * (samples[i].G_p_I + samples[i].G_R_I * lever);
      const Eigen::Vector3d r = samples[i].E_p_r - (q + a.E_p_G);
      Eigen::Matrix<double, 3, 5> J;
      J.leftCols<2>() = hat(q).leftCols<2>();
      J.rightCols<3>() = -Eigen::Matrix3d::Identity();
      H.noalias() += J.transpose() * info[i] * J;
      g.noalias() += J.transpose() * info[i] * r;
    }
    const double w = 1.0 / (sigma * sigma);
    H.topLeftCorner<2, 2>() += w * Eigen::Matrix2d::Identity();
    g.head<2>() += w * d;  // the prior's residual is d itself
    // r(x) = r + J x to first order: the weighted least-squares step is -(J^T W J)^-1 J^T W r.
    const Vector5d x = -H.ldlt().solve(g);
    if (!x.allFinite()) return;
    d += x.head<2>();
    a.E_p_G += x.tail<3>();
  }
  a.tilt_correction_rad = d;
  a.E_R_G = tilt_correction_rotation(d) * base;
  const Matrix5d C = H.ldlt().solve(Matrix5d::Identity());
  a.tilt_correction_sigma_rad = C.diagonal().head<2>().cwiseMax(0.0).cwiseSqrt();
}

AlignmentResult failure(std::string reason) {
  AlignmentResult r;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

void AlignmentOptions::bind(ConfigSection& s) {
  s.field("min_samples", min_samples, "fewer synchronised GNSS/LIVO epochs: no alignment");
  s.field("min_path_m", min_path_m,
          "horizontal extent (bounding-box diagonal) of the LIVO path needed to observe yaw");
  s.field("lever_arm_sigma_m", lever_arm_sigma_m,
          "prior sigma per axis around the rig's lever arm (0: lever arm fixed)");
  s.field("estimate_lever_arm", estimate_lever_arm, "false: the rig's lever arm is used as is");
  s.field("max_iterations", max_iterations, "Gauss-Newton iterations per fit");
  s.field("outlier_sigmas", outlier_sigmas,
          "samples whose Mahalanobis residual exceeds this after a first fit are dropped");
  s.field("tilt_sigma_rad", tilt_sigma_rad,
          "> 0: estimate a tilt correction of the gravity's level from the positions, with "
          "this prior sigma (rad); 0: the gravity's level as is");
}

Eigen::Matrix3d AlignmentResult::heading_rotation() const {
  // AngleAxisd for the yaw, as this was computed before the tilt correction existed: the
  // simulator's campus corridor turns a last-digit difference into decimetres.
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (tilt_correction_rad.isZero(0.0)) return yaw;
  return tilt_correction_rotation(tilt_correction_rad) * yaw;
}

Eigen::Matrix3d AlignmentResult::rotation_for_gravity(const Eigen::Vector3d& gravity_G) const {
  return heading_rotation() * tilt_to_enu(gravity_G);
}

Eigen::Matrix3d tilt_to_enu(const Eigen::Vector3d& gravity_G) {
  const double norm = gravity_G.norm();
  if (!(norm > 0.0)) return Eigen::Matrix3d::Identity();  // no direction to align
  const Eigen::Vector3d a = gravity_G / norm;
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  const Eigen::Vector3d axis = a.cross(down);  // |axis| = sin(angle), horizontal in ENU
  const double s = axis.norm();
  const double c = a.dot(down);
  if (s < 1e-12) {
    // Aligned: identity. Antiparallel: every horizontal axis is a shortest arc; take x.
    return c > 0.0 ? Eigen::Matrix3d::Identity() : so3::exp(Eigen::Vector3d(M_PI, 0.0, 0.0));
  }
  return so3::exp(axis * (std::atan2(s, c) / s));
}

Eigen::Vector3d alignment_residual(const AlignmentSample& s, const Eigen::Matrix3d& tilt,
                                   double yaw, const Eigen::Vector3d& E_p_G,
                                   const Eigen::Vector3d& lever_arm,
                                   Eigen::Matrix<double, 3, 7>* jacobian) {
  const Eigen::Matrix3d Rz = rot_z(yaw);
  const Eigen::Vector3d q = Rz * (tilt * (s.G_p_I + s.G_R_I * lever_arm));  // rotated antenna
  if (jacobian) {
    // d(Rz q0)/dyaw = e_z x (Rz q0); the residual takes minus the prediction's derivative.
    jacobian->col(0) = -Eigen::Vector3d(-q.y(), q.x(), 0.0);
    jacobian->block<3, 3>(0, 1) = -Eigen::Matrix3d::Identity();
    jacobian->block<3, 3>(0, 4) = -Rz * tilt * s.G_R_I;
  }
  return s.E_p_r - (q + E_p_G);
}

AlignmentResult align_to_enu(const std::vector<AlignmentSample>& samples,
                             const Eigen::Vector3d& gravity_G,
                             const Eigen::Vector3d& lever_arm_guess,
                             const AlignmentOptions& options) {
  const int n = static_cast<int>(samples.size());
  if (n < options.min_samples || n < 3) {
    return failure("only " + std::to_string(n) + " GNSS/LIVO samples, need " +
                   std::to_string(std::max(options.min_samples, 3)));
  }
  const Eigen::Matrix3d tilt = tilt_to_enu(gravity_G);

  // Horizontal extent = diagonal of the bounding box of the tilted path: for a straight path it
  // is the path's length, whatever its direction.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& s : samples) {
    const Eigen::Vector2d h = (tilt * s.G_p_I).head<2>();
    lo = lo.cwiseMin(h);
    hi = hi.cwiseMax(h);
  }
  const double extent = (hi - lo).norm();
  if (!(extent >= options.min_path_m)) {
    char text[128];
    std::snprintf(text, sizeof(text), "horizontal path extent %.2f m is below min_path_m %.2f m",
                  extent, options.min_path_m);
    return failure(text);
  }

  // Initial yaw: 2D weighted Kabsch between the tilted LIVO antenna positions a and the GNSS
  // positions b, each sample weighted by its inverse mean horizontal variance.
  std::vector<Eigen::Matrix3d> info(samples.size());
  std::vector<Eigen::Vector3d> a(samples.size());
  std::vector<double> w(samples.size());
  Eigen::Vector3d a_mean = Eigen::Vector3d::Zero(), b_mean = Eigen::Vector3d::Zero();
  double w_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto& s = samples[i];
    info[i] = s.covariance.inverse();
    a[i] = tilt * (s.G_p_I + s.G_R_I * lever_arm_guess);
    w[i] = 2.0 / s.covariance.topLeftCorner<2, 2>().trace();
    a_mean += w[i] * a[i];
    b_mean += w[i] * s.E_p_r;
    w_sum += w[i];
  }
  a_mean /= w_sum;
  b_mean /= w_sum;
  double dot = 0.0, cross = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d da = (a[i] - a_mean).head<2>();
    const Eigen::Vector2d db = (samples[i].E_p_r - b_mean).head<2>();
    dot += w[i] * da.dot(db);
    cross += w[i] * (da.x() * db.y() - da.y() * db.x());
  }
  Fit fit;
  fit.yaw = std::atan2(cross, dot);
  fit.E_p_G = b_mean - rot_z(fit.yaw) * a_mean;
  fit.lever = lever_arm_guess;

  // A zero sigma is an infinitely strong prior: the same as a fixed lever arm.
  const int np = options.estimate_lever_arm && options.lever_arm_sigma_m > 0.0 ? 7 : 4;
  const double prior_weight =
      np == 7 ? 1.0 / (options.lever_arm_sigma_m * options.lever_arm_sigma_m) : 0.0;
  std::vector<bool> keep(samples.size(), true);
  gauss_newton(samples, keep, info, tilt, lever_arm_guess, prior_weight, np,
               options.max_iterations, fit);

  // Outliers: r^T C^-1 r is chi-square with 3 dof for a good sample. Dropping above
  // outlier_sigmas^2 (16 for 4) treats the whitened 3D residual like a 1D sigma test: a good
  // sample exceeds it with probability ~0.1%, and an error of outlier_sigmas sigmas along any
  // single axis already does. The threshold is scaled by a robust variance factor (median of
  // the chi-squares over its expected value, when above 1) so that receiver covariances that
  // are too optimistic do not drop a large part of the data.
  std::vector<double> chi2(samples.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r =
        alignment_residual(samples[i], tilt, fit.yaw, fit.E_p_G, fit.lever);
    chi2[i] = r.dot(info[i] * r);
  }
  std::vector<double> sorted = chi2;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double scale = std::max(1.0, sorted[n / 2] / kChi2Median3);
  const double threshold = options.outlier_sigmas * options.outlier_sigmas * scale;
  int outliers = 0;
  for (int i = 0; i < n; ++i) {
    if (!(chi2[i] <= threshold)) {
      keep[i] = false;
      ++outliers;
    }
  }
  const int kept = n - outliers;
  if (kept < options.min_samples || kept < 3) {
    return failure(std::to_string(outliers) + " of " + std::to_string(n) +
                   " samples are outliers after the first fit; " + std::to_string(kept) +
                   " left, need " + std::to_string(std::max(options.min_samples, 3)));
  }
  if (outliers > 0) {
    gauss_newton(samples, keep, info, tilt, lever_arm_guess, prior_weight, np,
                 options.max_iterations, fit);
  }

  double weighted_ssr = 0.0, ssr = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const Eigen::Vector3d r =
        alignment_residual(samples[i], tilt, fit.yaw, fit.E_p_G, fit.lever);
    weighted_ssr += r.dot(info[i] * r);
    ssr += r.squaredNorm();
  }
  AlignmentResult result;
  // Fixed lever arm: its rows and columns stay zero (known exactly).
  result.covariance.topLeftCorner(np, np) = fit.normal.topLeftCorner(np, np).ldlt().solve(
      Eigen::MatrixXd::Identity(np, np));
  const int dof = 3 * kept - np;
  const double variance_factor = dof > 0 ? weighted_ssr / dof : 1.0;
  if (variance_factor > 1.0) result.covariance *= variance_factor;
  if (!result.covariance.allFinite() || !std::isfinite(fit.yaw) || !fit.E_p_G.allFinite() ||
      !fit.lever.allFinite()) {
    return failure("alignment normal equations are singular");
  }

  result.ok = true;
  result.yaw_rad = std::remainder(fit.yaw, 2.0 * M_PI);  // [-pi, pi]
  if (result.yaw_rad <= -M_PI) result.yaw_rad += 2.0 * M_PI;
  result.E_R_G = rot_z(result.yaw_rad) * tilt;
  result.E_p_G = fit.E_p_G;
  if (options.tilt_sigma_rad > 0.0) {
    estimate_tilt_correction(samples, keep, info, fit.lever, options.tilt_sigma_rad, result);
    ssr = 0.0;
    for (int i = 0; i < n; ++i) {
      if (keep[i]) ssr += alignment_misfit(result, samples[i]).squaredNorm();
    }
  }
  result.lever_arm = fit.lever;
  result.rms_m = std::sqrt(ssr / kept);
  result.samples = kept;
  result.outliers = outliers;
  return result;
}

Eigen::Vector3d alignment_misfit(const AlignmentResult& a, const AlignmentSample& s) {
  return s.E_p_r - (a.E_R_G * (s.G_p_I + s.G_R_I * a.lever_arm) + a.E_p_G);
}

Eigen::Vector3d condition_on_fix(const AlignmentResult& a, const AlignmentSample& fix,
                                 esikf::State& x, esikf::Covariance& P, bool with_map_offset) {
  namespace idx = esikf::idx;
  const Eigen::Vector3d residual = alignment_misfit(a, fix);
  const Eigen::Matrix3d misfit = Eigen::Matrix3d::Identity() * a.rms_m * a.rms_m;
  P.middleRows<3>(idx::pos).setZero();
  P.middleCols<3>(idx::pos).setZero();
  P.block<3, 3>(idx::pos, idx::pos) = misfit;
  if (with_map_offset) {
    P.middleRows<3>(idx::map_offset).setZero();
    P.middleCols<3>(idx::map_offset).setZero();
    P.block<3, 3>(idx::map_offset, idx::map_offset) = misfit;
    P.block<3, 3>(idx::pos, idx::map_offset) = misfit;
    P.block<3, 3>(idx::map_offset, idx::pos) = misfit;
  }
  // d(E_R_G p + E_p_G)/d(dp): the state's position error is additive in G.
  Eigen::Matrix<double, 3, idx::dim> H = Eigen::Matrix<double, 3, idx::dim>::Zero();
  H.block<3, 3>(0, idx::pos) = a.E_R_G;
  const Eigen::Matrix3d S = H * P * H.transpose() + fix.covariance;
  // A fix the alignment cannot explain (an NLOS-dragged filter position) is no information:
  // chi-square, 3 dof, 0.999.
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  if (!(residual.dot(S_ldlt.solve(residual)) < 16.27)) return Eigen::Vector3d::Zero();
  // K = P H^T S^-1, S symmetric.
  const Eigen::Matrix<double, idx::dim, 3> K = S_ldlt.solve(H * P).transpose();
  const esikf::ErrorVector dx = K * residual;
  x = esikf::boxplus(x, dx);
  // Joseph form: P stays symmetric positive definite whatever the gain's rounding.
  const esikf::Covariance IKH = esikf::Covariance::Identity() - K * H;
  P = IKH * P * IKH.transpose() + K * fix.covariance * K.transpose();
  P = 0.5 * (P + P.transpose());
  return dx.segment<3>(idx::pos);
}

}  // namespace livgo::fusion
