#include "core/lie.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace livgo {
namespace {

// Below this angle the closed-form coefficients lose digits to cancellation; the Taylor series
// (kept to theta^4) is exact to double precision there.
constexpr double kSmallAngle = 1e-3;

// Coefficients of K = hat(phi) and K^2 (theta = |phi|) in the closed forms below.
struct SinCoefficients {
  double a;  // sin(theta) / theta
  double b;  // (1 - cos(theta)) / theta^2
  double c;  // (theta - sin(theta)) / theta^3
};

SinCoefficients sin_coefficients(double theta) {
  const double theta2 = theta * theta;
  if (theta < kSmallAngle) {
    return {1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0,
            0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0,
            1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0};
  }
  const double sin_theta = std::sin(theta);
  const double half_sinc = std::sin(0.5 * theta) / (0.5 * theta);
  // 2 sin^2(theta/2) avoids the cancellation in 1 - cos(theta).
  return {sin_theta / theta, 0.5 * half_sinc * half_sinc, (theta - sin_theta) / (theta2 * theta)};
}

// 1/theta^2 - (1 + cos(theta)) / (2 theta sin(theta)), the K^2 coefficient of Jr^-1 and Jl^-1.
double inverse_jacobian_coefficient(double theta) {
  const double theta2 = theta * theta;
  if (theta < kSmallAngle) {
    return 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
  }
  // (1 + cos) / sin == cot(theta / 2), which stays finite at theta = pi.
  return 1.0 / theta2 - std::cos(0.5 * theta) / (std::sin(0.5 * theta) * 2.0 * theta);
}

}  // namespace

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Eigen::Matrix3d normalize_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  // A reflection is not a rotation: flip the axis of the smallest singular value instead.
  if ((u * v.transpose()).determinant() < 0.0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

namespace so3 {

Eigen::Matrix3d exp(const Eigen::Vector3d& phi) {
  const SinCoefficients k = sin_coefficients(phi.norm());
  const Eigen::Matrix3d phi_hat = hat(phi);
  return Eigen::Matrix3d::Identity() + k.a * phi_hat + k.b * phi_hat * phi_hat;
}

Eigen::Vector3d log(const Eigen::Matrix3d& rotation) {
  // Via the quaternion (Eigen uses Shepperd's method): stays accurate near 0 and near pi, where
  // the trace/antisymmetric-part formulas lose precision.
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // angle in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();  // sin(theta / 2)
  if (n < 1e-15) return 2.0 * v / q.w();
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const SinCoefficients k = sin_coefficients(phi.norm());
  const Eigen::Matrix3d phi_hat = hat(phi);
  return Eigen::Matrix3d::Identity() - k.b * phi_hat + k.c * phi_hat * phi_hat;
}

Eigen::Matrix3d right_jacobian_inv(const Eigen::Vector3d& phi) {
  const Eigen::Matrix3d phi_hat = hat(phi);
  return Eigen::Matrix3d::Identity() + 0.5 * phi_hat +
         inverse_jacobian_coefficient(phi.norm()) * phi_hat * phi_hat;
}

Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi) {
  const SinCoefficients k = sin_coefficients(phi.norm());
  const Eigen::Matrix3d phi_hat = hat(phi);
  return Eigen::Matrix3d::Identity() + k.b * phi_hat + k.c * phi_hat * phi_hat;
}

Eigen::Matrix3d left_jacobian_inv(const Eigen::Vector3d& phi) {
  const Eigen::Matrix3d phi_hat = hat(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * phi_hat +
         inverse_jacobian_coefficient(phi.norm()) * phi_hat * phi_hat;
}

}  // namespace so3

namespace se3 {

Eigen::Isometry3d exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = so3::exp(phi);
  pose.translation() = so3::left_jacobian(phi) * rho;
  return pose;
}

Vector6d log(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d phi = so3::log(pose.linear());
  Vector6d xi;
  xi.head<3>() = so3::left_jacobian_inv(phi) * pose.translation();
  xi.tail<3>() = phi;
  return xi;
}

}  // namespace se3
}  // namespace livgo
