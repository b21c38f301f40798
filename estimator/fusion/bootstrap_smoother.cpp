#include "estimator/fusion/bootstrap_smoother.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace livgo::fusion {
namespace {

// Per axis: the correction, the fixes' slow error, the odometry's scale error.
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

void update(Vec3& x, Mat3& P, const Eigen::RowVector3d& h, double z, double r) {
  const double s = h * P * h.transpose() + r;
  const Vec3 k = P * h.transpose() / s;
  x += k * (z - h * x);
  P -= k * h * P;
  P = 0.5 * (P + P.transpose());
}

}  // namespace

std::vector<Eigen::Vector3d> smooth_span_corrections(const std::vector<SpanNode>& nodes,
                                                     const std::vector<SpanFix>& fixes,
                                                     const Eigen::Vector3d& end_correction,
                                                     double end_variance, double max_gap_s,
                                                     const SpanSmootherOptions& options) {
  const size_t n = nodes.size();
  std::vector<Eigen::Vector3d> out(n, end_correction);
  if (n == 0) return out;
  // Fixes by node.
  std::vector<std::vector<const SpanFix*>> at(n);
  for (const SpanFix& f : fixes) {
    const auto it = std::lower_bound(nodes.begin(), nodes.end(), f.t_s,
                                     [](const SpanNode& a, double t) { return a.t_s < t; });
    size_t k = static_cast<size_t>(it - nodes.begin());
    if (k == n || (k > 0 && f.t_s - nodes[k - 1].t_s < nodes[k].t_s - f.t_s)) --k;
    if (std::abs(nodes[k].t_s - f.t_s) <= max_gap_s) at[k].push_back(&f);
  }
  const bool slow_error = options.fix_bias_walk_m_per_sqrt_s >= 0.0;
  const double walk2 =
      slow_error ? options.fix_bias_walk_m_per_sqrt_s * options.fix_bias_walk_m_per_sqrt_s : 0.0;
  const double noise2 = options.fix_noise_m * options.fix_noise_m;
  // The correction and the fixes' slow error are unknown at the start: the fixes give their
  // sum, the end the correction.
  constexpr double kFree = 1e6;
  const Eigen::RowVector3d fix_row(1.0, slow_error ? 1.0 : 0.0, 0.0), end_row(1.0, 0.0, 0.0);
  const double scale_walk2 =
      options.odometry_scale_walk_per_sqrt_m * options.odometry_scale_walk_per_sqrt_m;
  std::vector<Vec3> xf(n), xp(n);
  std::vector<Mat3> pf(n), pp(n), transition(n, Mat3::Identity());
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 x = Vec3::Zero();
    Mat3 P = Mat3::Zero();
    P(0, 0) = kFree;
    double last_fix_variance = -1.0;  // none yet: the slow error is zero until the first fix
    for (size_t k = 0; k < n; ++k) {
      if (k > 0) {
        Mat3& F = transition[k];
        F(0, 2) = nodes[k].displacement[axis];
        x = F * x;
        P = F * P * F.transpose();
        P(0, 0) += std::max(0.0, nodes[k].drift_variance[axis]);
        if (nodes[k].lidar_information < options.weak_lidar_information) {
          P(2, 2) += scale_walk2 * nodes[k].displacement.norm();
        }
        if (last_fix_variance >= 0.0) P(1, 1) += walk2 * (nodes[k].t_s - nodes[k - 1].t_s);
      }
      if (slow_error) {
        for (const SpanFix* f : at[k]) {
          const double v = f->variance[axis];
          P(1, 1) += last_fix_variance < 0.0 ? kFree : std::max(0.0, v - last_fix_variance);
          last_fix_variance = v;
        }
      } else if (!at[k].empty()) {
        last_fix_variance = 0.0;
      }
      xp[k] = x;
      pp[k] = P;
      for (const SpanFix* f : at[k]) {
        const double own = std::max(1e-6, f->variance[axis]);
        update(x, P, fix_row, f->misfit[axis],
               slow_error ? std::max(1e-6, std::min(own, noise2)) : own);
      }
      if (k + 1 == n) update(x, P, end_row, end_correction[axis], std::max(1e-12, end_variance));
      xf[k] = x;
      pf[k] = P;
    }
    // Backward pass; the pseudo-inverse, because a node with no growth after it has a singular
    // prediction and shares its successor's correction.
    Vec3 xs = xf[n - 1];
    out[n - 1][axis] = xs[0];
    for (size_t k = n - 1; k-- > 0;) {
      const Mat3 gain = pf[k] * transition[k + 1].transpose() *
                        pp[k + 1].completeOrthogonalDecomposition().pseudoInverse();
      xs = xf[k] + gain * (xs - xp[k + 1]);
      out[k][axis] = xs[0];
    }
  }
  return out;
}

}  // namespace livgo::fusion
