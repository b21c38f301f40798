#include "eval/alignment.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/error.hpp"
#include "core/lie.hpp"

namespace livgo::eval {
namespace {

std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, int count, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

Similarity random_similarity(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Similarity s;
  s.rotation = so3::exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  s.translation = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 100.0;
  s.scale = scale;
  return s;
}

std::vector<Eigen::Vector3d> transformed(const Similarity& s,
                                         const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& x : p) out.push_back(s.scale * s.rotation * x + s.translation);
  return out;
}

double max_residual(const Similarity& s, const std::vector<Eigen::Vector3d>& from,
                    const std::vector<Eigen::Vector3d>& to) {
  double worst = 0.0;
  const auto mapped = transformed(s, from);
  for (size_t i = 0; i < to.size(); ++i) worst = std::max(worst, (mapped[i] - to[i]).norm());
  return worst;
}

TEST(Alignment, Se3RecoversAKnownRigidTransform) {
  std::mt19937 rng(1);
  const auto est = random_points(rng, 50, 20.0);
  Similarity truth;
  truth.rotation = so3::exp(Eigen::Vector3d(0.1, -0.4, 1.2));
  truth.translation = Eigen::Vector3d(12.0, -7.5, 3.0);
  const auto gt = transformed(truth, est);
  const Similarity s = umeyama_alignment(est, gt, AlignMode::se3);
  EXPECT_LT((s.rotation - truth.rotation).norm(), 1e-12);
  EXPECT_LT((s.translation - truth.translation).norm(), 1e-10);
  EXPECT_DOUBLE_EQ(s.scale, 1.0);
  EXPECT_LT(max_residual(s, est, gt), 1e-10);
}

TEST(Alignment, Sim3RecoversScaleAndSe3DoesNot) {
  std::mt19937 rng(2);
  const auto est = random_points(rng, 40, 10.0);
  Similarity truth;
  truth.rotation = so3::exp(Eigen::Vector3d(0.3, 0.2, -0.1));
  truth.translation = Eigen::Vector3d(1, 2, 3);
  truth.scale = 2.0;
  const auto gt = transformed(truth, est);
  const Similarity sim3 = umeyama_alignment(est, gt, AlignMode::sim3);
  EXPECT_NEAR(sim3.scale, 2.0, 1e-12);
  EXPECT_LT(max_residual(sim3, est, gt), 1e-10);
  const Similarity se3 = umeyama_alignment(est, gt, AlignMode::se3);
  EXPECT_EQ(se3.scale, 1.0);
  EXPECT_GT(max_residual(se3, est, gt), 1.0);  // half the spread cannot be explained rigidly
}

TEST(Alignment, NoneIsIdentity) {
  const std::vector<Eigen::Vector3d> a{{0, 0, 0}, {1, 0, 0}}, b{{5, 5, 5}, {6, 5, 5}};
  const Similarity s = umeyama_alignment(a, b, AlignMode::none);
  EXPECT_EQ(s.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(s.translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.scale, 1.0);
}

TEST(Alignment, PropertyRandomlyTransformedCopiesAlignToZero) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const auto est = random_points(rng, 3 + trial, 50.0);
    for (AlignMode mode : {AlignMode::se3, AlignMode::sim3}) {
      const double scale = mode == AlignMode::sim3 ? std::exp(trial * 0.1 - 2.5) : 1.0;
      const Similarity truth = random_similarity(rng, scale);
      const auto gt = transformed(truth, est);
      const Similarity s = umeyama_alignment(est, gt, mode);
      EXPECT_LT(max_residual(s, est, gt), 1e-9) << "trial " << trial << " " << to_string(mode);
      EXPECT_NEAR(s.scale, scale, 1e-9 * scale);
    }
  }
}

TEST(Alignment, PoseApplicationRotatesOrientationAndScalesPositionOnly) {
  Similarity s;
  s.rotation = so3::exp(Eigen::Vector3d(0, 0, M_PI / 2));
  s.translation = Eigen::Vector3d(1, 0, 0);
  s.scale = 3.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1, 0, 0);
  const Eigen::Isometry3d out = s.apply(pose);
  EXPECT_LT((out.translation() - Eigen::Vector3d(1, 3, 0)).norm(), 1e-15);
  EXPECT_LT((out.linear() - s.rotation).norm(), 1e-15);
}

TEST(Alignment, TooFewPointsOrNoSpreadIsAnError) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(umeyama_alignment(two, two, AlignMode::se3), Error);
  const std::vector<Eigen::Vector3d> still(5, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(umeyama_alignment(still, still, AlignMode::sim3), Error);
}

TEST(Alignment, ParsesModeNames) {
  EXPECT_EQ(parse_align_mode("sim3"), AlignMode::sim3);
  EXPECT_EQ(parse_align_mode("se3"), AlignMode::se3);
  EXPECT_EQ(parse_align_mode("none"), AlignMode::none);
  EXPECT_FALSE(parse_align_mode("SE3"));
}

TEST(OriginChange, PositionsGoExactlyThroughEcef) {
  const geo::Geodetic a{31.0256, 121.442, 12.0};
  const geo::EnuFrame frame_a(a);
  const geo::Geodetic b = frame_a.to_geodetic(Eigen::Vector3d(300.0, 400.0, 0.0));  // 500 m away
  Trajectory t;
  t.enu_origin = a;
  StampedPose p;
  p.position = Eigen::Vector3d(10.0, -20.0, 3.0);
  p.orientation = Eigen::Quaterniond(so3::exp(Eigen::Vector3d(0.1, 0.2, 0.3)));
  t.poses.push_back(p);
  const Trajectory moved = express_at_origin(t, b);
  ASSERT_TRUE(moved.enu_origin);
  const geo::EnuFrame frame_b(b);
  const Eigen::Vector3d ecef = frame_a.to_ecef(p.position);
  EXPECT_LT((frame_b.to_ecef(moved.poses[0].position) - ecef).norm(), 1e-8);
  // The orientation is the same body attitude seen in the other frame's axes.
  const Eigen::Matrix3d R_ecef_body_a =
      frame_a.rotation_from_ecef().transpose() * p.orientation.toRotationMatrix();
  const Eigen::Matrix3d R_ecef_body_b =
      frame_b.rotation_from_ecef().transpose() * moved.poses[0].orientation.toRotationMatrix();
  EXPECT_LT((R_ecef_body_a - R_ecef_body_b).norm(), 1e-12);
  // And the change of frame is a rigid transform (ENU frames are Cartesian).
  const Eigen::Isometry3d T = enu_to_enu(a, b);
  EXPECT_LT((T * p.position - moved.poses[0].position).norm(), 1e-8);
  EXPECT_GT((moved.poses[0].position - p.position).norm(), 400.0);
}

}  // namespace
}  // namespace livgo::eval
