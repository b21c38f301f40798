#include "core/lie.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace livgo {
namespace {

constexpr double kPi = 3.14159265358979323846;

class LieTest : public ::testing::Test {
 protected:
  Eigen::Vector3d random_unit_vector() {
    std::normal_distribution<double> normal(0.0, 1.0);
    return Eigen::Vector3d(normal(rng_), normal(rng_), normal(rng_)).normalized();
  }

  // Random rotation vectors with angles from tiny to just below pi, plus exact edge cases.
  std::vector<Eigen::Vector3d> sample_rotation_vectors() {
    std::vector<Eigen::Vector3d> samples = {
        Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-10, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.5)};
    const std::vector<double> angles = {1e-12,    1e-10,      1e-7,       1e-5,      9.99e-4,
                                        1.001e-3, 0.01,       0.3,        1.0,       2.0,
                                        3.0,      kPi - 1e-3, kPi - 1e-6, kPi - 1e-9};
    for (const double angle : angles) {
      for (int i = 0; i < 10; ++i) samples.push_back(angle * random_unit_vector());
    }
    std::uniform_real_distribution<double> uniform_angle(0.0, kPi - 1e-3);
    for (int i = 0; i < 200; ++i) samples.push_back(uniform_angle(rng_) * random_unit_vector());
    return samples;
  }

  double random_uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

  std::mt19937 rng_{12345};
};

bool is_rotation(const Eigen::Matrix3d& r, double tol) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < tol &&
         std::abs(r.determinant() - 1.0) < tol;
}

TEST_F(LieTest, HatVee) {
  const Eigen::Vector3d v(0.3, -1.2, 2.5);
  const Eigen::Vector3d w(-0.7, 0.1, 0.4);
  EXPECT_LT((hat(v) * w - v.cross(w)).norm(), 1e-15);
  EXPECT_EQ(vee(hat(v)), v);
  EXPECT_EQ(hat(v).transpose(), -hat(v));
}

TEST_F(LieTest, ExpIsRotationAndMatchesAngleAxis) {
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    const Eigen::Matrix3d r = so3::exp(phi);
    EXPECT_TRUE(is_rotation(r, 1e-14)) << phi.transpose();
    const double angle = phi.norm();
    const Eigen::Matrix3d expected = angle > 0.0
                                         ? Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
    EXPECT_LT((r - expected).norm(), 1e-14) << phi.transpose();
  }
}

TEST_F(LieTest, LogOfExpRecoversVector) {
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    const Eigen::Vector3d back = so3::log(so3::exp(phi));
    // Relative accuracy matters for tiny angles, absolute near pi.
    EXPECT_LT((back - phi).norm(), 1e-9 * std::min(1.0, phi.norm()) + 1e-15) << phi.transpose();
  }
  EXPECT_LT((so3::log(so3::exp(Eigen::Vector3d(1e-10, -2e-10, 3e-10))) -
             Eigen::Vector3d(1e-10, -2e-10, 3e-10))
                .norm(),
            1e-24);
  EXPECT_EQ(so3::log(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

TEST_F(LieTest, ExpOfLogRecoversRotationIncludingExactlyPi) {
  std::vector<Eigen::Matrix3d> rotations;
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) rotations.push_back(so3::exp(phi));
  // Exactly pi about coordinate and random axes, where the axis sign is arbitrary.
  rotations.push_back(Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
  rotations.push_back(Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal());
  rotations.push_back(Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal());
  for (int i = 0; i < 20; ++i) {
    rotations.push_back(Eigen::AngleAxisd(kPi, random_unit_vector()).toRotationMatrix());
  }
  for (int i = 0; i < 20; ++i) {
    rotations.push_back(Eigen::AngleAxisd(kPi + random_uniform(-1e-8, 1e-8), random_unit_vector())
                            .toRotationMatrix());
  }
  for (const Eigen::Matrix3d& r : rotations) {
    const Eigen::Vector3d phi = so3::log(r);
    EXPECT_LE(phi.norm(), kPi + 1e-12);
    EXPECT_LT((so3::exp(phi) - r).norm(), 1e-13) << r;
  }
}

TEST_F(LieTest, LogNearPiKeepsAccurateAngleAndAxis) {
  const Eigen::Vector3d axis = random_unit_vector();
  for (const double delta : {1e-3, 1e-6, 1e-9, 1e-12}) {
    const Eigen::Vector3d phi = (kPi - delta) * axis;
    const Eigen::Vector3d back = so3::log(Eigen::AngleAxisd(kPi - delta, axis).toRotationMatrix());
    EXPECT_NEAR(back.norm(), kPi - delta, 1e-13) << delta;
    EXPECT_LT((back - phi).norm(), 1e-12) << delta;
  }
}

// Central difference of phi_plus -> log(exp(phi)^T exp(phi_plus)).
Eigen::Matrix3d numerical_right_jacobian(const Eigen::Vector3d& phi) {
  constexpr double kEps = 1e-6;
  const Eigen::Matrix3d r_inv = so3::exp(phi).transpose();
  Eigen::Matrix3d jacobian;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d step = kEps * Eigen::Vector3d::Unit(i);
    jacobian.col(i) =
        (so3::log(r_inv * so3::exp(phi + step)) - so3::log(r_inv * so3::exp(phi - step))) /
        (2.0 * kEps);
  }
  return jacobian;
}

TEST_F(LieTest, RightJacobianMatchesNumericalDifferences) {
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    // Numerical differences at |phi| ~ pi hit the log branch cut; keep clear of it.
    if (phi.norm() > kPi - 1e-2) continue;
    const Eigen::Matrix3d numerical = numerical_right_jacobian(phi);
    EXPECT_LT((so3::right_jacobian(phi) - numerical).cwiseAbs().maxCoeff(), 1e-6)
        << phi.transpose();
  }
}

TEST_F(LieTest, RightJacobianFirstOrderProperty) {
  const Eigen::Vector3d phi(0.4, -1.1, 0.7);
  const Eigen::Vector3d dphi(1e-5, 2e-5, -1.5e-5);
  const Eigen::Matrix3d lhs = so3::exp(phi + dphi);
  const Eigen::Matrix3d rhs = so3::exp(phi) * so3::exp(so3::right_jacobian(phi) * dphi);
  EXPECT_LT((lhs - rhs).norm(), 1e-9);
  // Inverse: log(exp(phi) exp(dphi)) ~= phi + Jr^-1 dphi.
  const Eigen::Vector3d composed = so3::log(so3::exp(phi) * so3::exp(dphi));
  EXPECT_LT((composed - (phi + so3::right_jacobian_inv(phi) * dphi)).norm(), 1e-9);
  // Left version.
  const Eigen::Matrix3d left_rhs = so3::exp(so3::left_jacobian(phi) * dphi) * so3::exp(phi);
  EXPECT_LT((lhs - left_rhs).norm(), 1e-9);
}

TEST_F(LieTest, JacobianInversesAndLeftRightRelation) {
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
    EXPECT_LT((so3::right_jacobian_inv(phi) * so3::right_jacobian(phi) - identity).norm(), 1e-12)
        << phi.transpose();
    EXPECT_LT((so3::left_jacobian_inv(phi) * so3::left_jacobian(phi) - identity).norm(), 1e-12)
        << phi.transpose();
    EXPECT_LT((so3::left_jacobian(phi) - so3::right_jacobian(-phi)).norm(), 1e-15);
    EXPECT_LT((so3::left_jacobian_inv(phi) - so3::right_jacobian_inv(-phi)).norm(), 1e-15);
    EXPECT_LT((so3::left_jacobian(phi) - so3::exp(phi) * so3::right_jacobian(phi)).norm(), 1e-13);
  }
}

TEST_F(LieTest, JacobiansAreContinuousAcrossSmallAngleThreshold) {
  const Eigen::Vector3d axis = random_unit_vector();
  const Eigen::Vector3d below = (1e-3 - 1e-12) * axis;
  const Eigen::Vector3d above = (1e-3 + 1e-12) * axis;
  EXPECT_LT((so3::exp(below) - so3::exp(above)).norm(), 1e-11);
  EXPECT_LT((so3::right_jacobian(below) - so3::right_jacobian(above)).norm(), 1e-11);
  EXPECT_LT((so3::right_jacobian_inv(below) - so3::right_jacobian_inv(above)).norm(), 1e-11);
}

TEST_F(LieTest, NormalizeRotation) {
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    const Eigen::Matrix3d r = so3::exp(phi);
    EXPECT_LT((normalize_rotation(r) - r).norm(), 1e-14);
    Eigen::Matrix3d noisy = r;
    for (int i = 0; i < 9; ++i) noisy(i / 3, i % 3) += random_uniform(-1e-4, 1e-4);
    const Eigen::Matrix3d fixed = normalize_rotation(noisy);
    EXPECT_TRUE(is_rotation(fixed, 1e-14));
    EXPECT_LT((fixed - r).norm(), 1e-3);
  }
  // A reflection is projected onto a proper rotation.
  const Eigen::Matrix3d reflection = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  EXPECT_TRUE(is_rotation(normalize_rotation(reflection), 1e-14));
}

TEST_F(LieTest, Se3ExpLogRoundTrip) {
  std::uniform_real_distribution<double> translation(-10.0, 10.0);
  for (const Eigen::Vector3d& phi : sample_rotation_vectors()) {
    Vector6d xi;
    xi << translation(rng_), translation(rng_), translation(rng_), phi;
    const Eigen::Isometry3d pose = se3::exp(xi);
    EXPECT_LT((pose.linear() - so3::exp(phi)).norm(), 1e-15);
    const Vector6d back = se3::log(pose);
    // Near pi, Jl^-1 amplifies the rotation error into the translation part.
    const double tol = phi.norm() > kPi - 1e-3 ? 1e-5 : 1e-10;
    EXPECT_LT((back - xi).norm(), tol) << xi.transpose();
    EXPECT_LT((se3::exp(back).matrix() - pose.matrix()).norm(), 1e-10) << xi.transpose();
  }
}

TEST_F(LieTest, Se3OrderingIsTranslationThenRotation) {
  Vector6d pure_translation;
  pure_translation << 1.0, 2.0, 3.0, 0.0, 0.0, 0.0;
  const Eigen::Isometry3d t = se3::exp(pure_translation);
  EXPECT_EQ(t.translation(), Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(t.linear(), Eigen::Matrix3d::Identity());

  Vector6d pure_rotation;
  pure_rotation << 0.0, 0.0, 0.0, 0.0, 0.0, kPi / 2;
  const Eigen::Isometry3d r = se3::exp(pure_rotation);
  EXPECT_LT((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);

  // A screw motion: rotate 90 deg about z while moving along the arc of a unit circle.
  Vector6d screw;
  screw << kPi / 2, 0.0, 0.0, 0.0, 0.0, kPi / 2;
  EXPECT_LT((se3::exp(screw).translation() - Eigen::Vector3d(1.0, 1.0, 0.0)).norm(), 1e-14);
}

}  // namespace
}  // namespace livgo
