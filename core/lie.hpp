// SO(3)/SE(3) helpers on Eigen double types.
//
// Conventions: a rotation vector phi has angle |phi| and axis phi/|phi|; exp(phi) is the
// active rotation matrix. Right perturbations: exp(phi + dphi) ~= exp(phi) exp(Jr(phi) dphi);
// left: exp(phi + dphi) ~= exp(Jl(phi) dphi) exp(phi), with Jl(phi) = Jr(-phi) = exp(phi) Jr(phi).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace livgo {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Skew-symmetric matrix with hat(v) * w == v.cross(w).
Eigen::Matrix3d hat(const Eigen::Vector3d& v);
// Inverse of hat. Uses the antisymmetric part of m, so it is also well defined for
// not-quite-skew input.
Eigen::Vector3d vee(const Eigen::Matrix3d& m);
// Nearest rotation matrix in the Frobenius norm (SVD projection, det forced to +1).
Eigen::Matrix3d normalize_rotation(const Eigen::Matrix3d& m);

namespace so3 {

// Rodrigues' formula; Taylor expansion for tiny angles.
Eigen::Matrix3d exp(const Eigen::Vector3d& phi);
// Rotation vector with angle in [0, pi]. At exactly pi the sign of the axis is arbitrary.
// Expects an orthonormal matrix (call normalize_rotation first if it has drifted).
Eigen::Vector3d log(const Eigen::Matrix3d& rotation);

Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi);
// Singular at |phi| = 2 pi; fine for |phi| <= pi (what log returns).
Eigen::Matrix3d right_jacobian_inv(const Eigen::Vector3d& phi);
Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d left_jacobian_inv(const Eigen::Vector3d& phi);

}  // namespace so3

namespace se3 {

// xi = [rho; phi]: translation part first (elements 0..2), rotation vector second (3..5).
// exp gives R = so3::exp(phi), t = so3::left_jacobian(phi) * rho.
Eigen::Isometry3d exp(const Vector6d& xi);
// Inverse of exp, same [rho; phi] ordering; rotation angle in [0, pi].
Vector6d log(const Eigen::Isometry3d& pose);

}  // namespace se3
}  // namespace livgo
