#include "estimator/esikf/state.hpp"

#include <cmath>

#include "core/lie.hpp"

namespace livgo::esikf {

Eigen::Matrix<double, 3, 2> s2_basis(const Eigen::Vector3d& g) {
  const Eigen::Vector3d u = g.normalized();
  // The world axis least aligned with g gives a well-conditioned first tangent vector.
  Eigen::Index axis = 0;
  u.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  const Eigen::Vector3d b1 = u.cross(e).normalized();
  const Eigen::Vector3d b2 = u.cross(b1);
  Eigen::Matrix<double, 3, 2> basis;
  basis << b1, b2;
  return basis;
}

Eigen::Vector3d s2_boxplus(const Eigen::Vector3d& g, const Eigen::Vector2d& d) {
  return so3::exp(s2_basis(g) * d) * g;
}

namespace {

// Rotation vector of the smallest rotation taking b onto the direction of a.
Eigen::Vector3d s2_rotation_vector(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d w = b.cross(a);
  const double s = w.norm();
  const double c = b.dot(a);
  if (s < 1e-12 * a.norm() * b.norm()) return w / (a.norm() * b.norm());
  return std::atan2(s, c) * w / s;
}

// d s2_rotation_vector(a, b) / d a.
Eigen::Matrix3d s2_rotation_vector_jacobian(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d w = b.cross(a);
  const double s = w.norm();
  const double c = b.dot(a);
  const Eigen::Matrix3d dw = hat(b);  // d(b x a)/da
  if (s < 1e-12 * a.norm() * b.norm()) return dw / (a.norm() * b.norm());
  const Eigen::Vector3d axis = w / s;
  const double theta = std::atan2(s, c);
  const Eigen::RowVector3d ds = axis.transpose() * dw;
  const Eigen::RowVector3d dc = b.transpose();
  const Eigen::RowVector3d dtheta = (c * ds - s * dc) / (s * s + c * c);
  return axis * dtheta + theta / s * (Eigen::Matrix3d::Identity() - axis * axis.transpose()) * dw;
}

}  // namespace

Eigen::Vector2d s2_boxminus(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // The rotation vector is orthogonal to b, so projecting onto b's tangent basis loses nothing.
  return s2_basis(b).transpose() * s2_rotation_vector(a, b);
}

State boxplus(const State& x, const ErrorVector& d) {
  State y = x;
  y.R = x.R * so3::exp(d.segment<3>(idx::rot));
  y.p += d.segment<3>(idx::pos);
  y.v += d.segment<3>(idx::vel);
  y.gyro_bias += d.segment<3>(idx::gyro_bias);
  y.accel_bias += d.segment<3>(idx::accel_bias);
  y.gravity = s2_boxplus(x.gravity, d.segment<2>(idx::gravity));
  y.inverse_exposure += d[idx::exposure];
  y.clock_bias_m += d.segment<kNumClockSystems>(idx::clock);
  y.clock_drift_mps += d[idx::drift];
  y.map_offset += d.segment<3>(idx::map_offset);
  return y;
}

ErrorVector boxminus(const State& a, const State& b) {
  ErrorVector d;
  d.segment<3>(idx::rot) = so3::log(b.R.transpose() * a.R);
  d.segment<3>(idx::pos) = a.p - b.p;
  d.segment<3>(idx::vel) = a.v - b.v;
  d.segment<3>(idx::gyro_bias) = a.gyro_bias - b.gyro_bias;
  d.segment<3>(idx::accel_bias) = a.accel_bias - b.accel_bias;
  d.segment<2>(idx::gravity) = s2_boxminus(a.gravity, b.gravity);
  d[idx::exposure] = a.inverse_exposure - b.inverse_exposure;
  d.segment<kNumClockSystems>(idx::clock) = a.clock_bias_m - b.clock_bias_m;
  d[idx::drift] = a.clock_drift_mps - b.clock_drift_mps;
  d.segment<3>(idx::map_offset) = a.map_offset - b.map_offset;
  return d;
}

Covariance boxminus_jacobian(const State& x, const State& x0) {
  Covariance J = Covariance::Identity();
  J.block<3, 3>(idx::rot, idx::rot) = so3::right_jacobian_inv(so3::log(x0.R.transpose() * x.R));
  // Gravity: e(d) = B(g0)^T v(Exp(B(g) d) g, g0), and d/dd [Exp(B d) g] = -hat(g) B.
  const Eigen::Matrix<double, 3, 2> basis = s2_basis(x.gravity);
  J.block<2, 2>(idx::gravity, idx::gravity) = s2_basis(x0.gravity).transpose() *
                                              s2_rotation_vector_jacobian(x.gravity, x0.gravity) *
                                              (-hat(x.gravity) * basis);
  return J;
}

Eigen::Matrix3d map_relative_position_covariance(const Covariance& P, bool map_offset_is_state) {
  if (!map_offset_is_state) return P.block<3, 3>(idx::pos, idx::pos);
  const Eigen::Matrix3d cross = P.block<3, 3>(idx::pos, idx::map_offset);
  return P.block<3, 3>(idx::pos, idx::pos) - cross - cross.transpose() +
         P.block<3, 3>(idx::map_offset, idx::map_offset);
}

void tie_map_offset_to_position(Covariance& P, const Eigen::Matrix3d& weak,
                                Eigen::Matrix<double, idx::dim, Eigen::Dynamic>* cross) {
  // T is the identity except the map-offset rows: [weak on pos, I - weak on map_offset].
  // Applied as row/column operations on the six affected rows (P' = T P T^T).
  const Eigen::Matrix3d keep = Eigen::Matrix3d::Identity() - weak;
  const auto apply_rows = [&](auto& M) {
    const Eigen::MatrixXd rows = weak * M.template middleRows<3>(idx::pos) +
                                 keep * M.template middleRows<3>(idx::map_offset);
    M.template middleRows<3>(idx::map_offset) = rows;
  };
  apply_rows(P);
  const Eigen::MatrixXd cols = P.middleCols<3>(idx::pos) * weak.transpose() +
                               P.middleCols<3>(idx::map_offset) * keep.transpose();
  P.middleCols<3>(idx::map_offset) = cols;
  P = 0.5 * (P + P.transpose()).eval();
  if (cross) apply_rows(*cross);
}

Covariance map_offset_tie_transition(const Eigen::Matrix3d& weak) {
  Covariance T = Covariance::Identity();
  T.block<3, 3>(idx::map_offset, idx::pos) = weak;
  T.block<3, 3>(idx::map_offset, idx::map_offset) = Eigen::Matrix3d::Identity() - weak;
  return T;
}

bool is_valid(const State& x) {
  const bool finite = x.R.allFinite() && x.p.allFinite() && x.v.allFinite() &&
                      x.gyro_bias.allFinite() && x.accel_bias.allFinite() &&
                      x.gravity.allFinite() && std::isfinite(x.inverse_exposure) &&
                      x.clock_bias_m.allFinite() && std::isfinite(x.clock_drift_mps) &&
                      x.map_offset.allFinite();
  if (!finite) return false;
  return (x.R.transpose() * x.R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         std::abs(x.R.determinant() - 1.0) < 1e-6;
}

}  // namespace livgo::esikf
