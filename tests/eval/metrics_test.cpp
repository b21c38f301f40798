#include "eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/lie.hpp"

namespace livgo::eval {
namespace {

const Time kStart = Time::from_ns(1400000000LL * Time::kNsPerSecond);
constexpr int64_t kMs = 1'000'000;

// A 3D trajectory that turns and climbs, so that every alignment is well determined.
StampedPose curvy_pose(double s) {
  StampedPose p;
  p.time = kStart.add_ns(std::llround(s * 1e9));
  p.position =
      Eigen::Vector3d(20.0 * std::cos(0.1 * s), 15.0 * std::sin(0.13 * s), 2.0 * std::sin(0.3 * s));
  p.orientation =
      Eigen::Quaterniond(so3::exp(Eigen::Vector3d(0.1 * std::sin(s), 0.05 * s, 0.2 * s)));
  return p;
}

Trajectory curvy(int count, double dt_s) {
  Trajectory t;
  for (int i = 0; i < count; ++i) t.poses.push_back(curvy_pose(i * dt_s));
  return t;
}

// Every pose mapped through x -> scale R x + t (orientations rotated by R).
Trajectory transformed(const Trajectory& t, const Similarity& s) {
  Trajectory out = t;
  for (StampedPose& p : out.poses) {
    p.position = s.scale * s.rotation * p.position + s.translation;
    p.orientation = Eigen::Quaterniond(s.rotation * p.orientation.toRotationMatrix());
  }
  return out;
}

EvalOptions with_align(AlignMode mode) {
  EvalOptions o;
  o.align = mode;
  return o;
}

TEST(ErrorStats, MatchNumpyConventions) {
  const ErrorStats s = error_stats({0.3, 0.4, 0.0, 0.5});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(0.125));
  EXPECT_DOUBLE_EQ(s.mean, 0.3);
  EXPECT_DOUBLE_EQ(s.median, 0.35);  // even count: mean of the two middle values
  EXPECT_DOUBLE_EQ(s.max, 0.5);
  EXPECT_DOUBLE_EQ(s.min, 0.0);
  EXPECT_NEAR(s.std, std::sqrt(0.035), 1e-15);  // population std (np.std)
  EXPECT_DOUBLE_EQ(error_stats({3.0, 1.0, 2.0}).median, 2.0);
  EXPECT_EQ(error_stats({}).count, 0u);
}

TEST(Ate, HandComputedFourPoses) {
  // Ground truth: a unit square. Errors by hand: (0.3,0,0), (0,0,0.4), 0, (0.3,0.4,0):
  // norms 0.3, 0.4, 0, 0.5; RMSE sqrt((0.09 + 0.16 + 0 + 0.25) / 4) = sqrt(0.125).
  Trajectory gt, est;
  const Eigen::Vector3d corners[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const Eigen::Vector3d errors[4] = {{0.3, 0, 0}, {0, 0, 0.4}, {0, 0, 0}, {0.3, 0.4, 0}};
  for (int i = 0; i < 4; ++i) {
    StampedPose g;
    g.time = kStart.add_ns(i * 100 * kMs);
    g.position = corners[i];
    StampedPose e = g;
    e.position += errors[i];
    if (i == 1) e.orientation = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ());
    gt.poses.push_back(g);
    est.poses.push_back(e);
  }
  const EvalResult r = evaluate(gt, est, with_align(AlignMode::none));
  EXPECT_EQ(r.matched, 4u);
  EXPECT_NEAR(r.ate_translation_m.rmse, 0.35355339059327373, 1e-15);
  EXPECT_NEAR(r.ate_translation_m.mean, 0.3, 1e-15);
  EXPECT_NEAR(r.ate_translation_m.median, 0.35, 1e-15);
  EXPECT_NEAR(r.ate_translation_m.max, 0.5, 1e-15);
  EXPECT_NEAR(r.ate_rotation_deg.max, 10.0, 1e-12);
  EXPECT_NEAR(r.ate_rotation_deg.mean, 2.5, 1e-12);
  EXPECT_NEAR(r.ate_rotation_deg.rmse, 5.0, 1e-12);
  // Unaligned ENU split: horizontal sqrt((0.09 + 0.25) / 4), vertical sqrt(0.16 / 4).
  EXPECT_NEAR(r.enu_unaligned.horizontal_rmse_m, std::sqrt(0.085), 1e-15);
  EXPECT_NEAR(r.enu_unaligned.vertical_rmse_m, 0.2, 1e-15);
  EXPECT_NEAR(r.enu_unaligned.horizontal_max_m, 0.5, 1e-15);
  EXPECT_NEAR(r.enu_unaligned.vertical_max_m, 0.4, 1e-15);
}

TEST(Ate, ConstantOffsetWithoutAlignmentIsThatOffset) {
  const Trajectory gt = curvy(300, 0.1);
  Similarity offset;
  offset.translation = Eigen::Vector3d(0.3, -0.4, 1.2);  // |offset| = 1.3
  const EvalResult r = evaluate(gt, transformed(gt, offset), with_align(AlignMode::none));
  EXPECT_NEAR(r.ate_translation_m.rmse, 1.3, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.mean, 1.3, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.max, 1.3, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.min, 1.3, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.std, 0.0, 1e-12);
  EXPECT_NEAR(r.ate_rotation_deg.max, 0.0, 1e-9);
  EXPECT_NEAR(r.enu_unaligned.horizontal_rmse_m, 0.5, 1e-12);
  EXPECT_NEAR(r.enu_unaligned.vertical_rmse_m, 1.2, 1e-12);
  // SE3 removes it; the unaligned figures stay.
  const EvalResult aligned = evaluate(gt, transformed(gt, offset), with_align(AlignMode::se3));
  EXPECT_LT(aligned.ate_translation_m.max, 1e-9);
  EXPECT_NEAR(aligned.enu_unaligned.vertical_rmse_m, 1.2, 1e-12);
}

TEST(Ate, Se3AlignmentOfARigidCopyIsZeroAndRecoversTheTransform) {
  const Trajectory gt = curvy(500, 0.1);
  Similarity truth;  // est = truth^-1 applied to gt, so the alignment est -> gt is truth
  truth.rotation = so3::exp(Eigen::Vector3d(0.2, -0.1, 2.0));
  truth.translation = Eigen::Vector3d(100.0, -50.0, 8.0);
  Similarity inverse;
  inverse.rotation = truth.rotation.transpose();
  inverse.translation = -(truth.rotation.transpose() * truth.translation);
  const EvalResult r = evaluate(gt, transformed(gt, inverse), with_align(AlignMode::se3));
  EXPECT_LT(r.ate_translation_m.max, 1e-9);
  EXPECT_LT(r.ate_rotation_deg.max, 1e-7);
  EXPECT_LT((r.alignment.rotation - truth.rotation).norm(), 1e-12);
  EXPECT_LT((r.alignment.translation - truth.translation).norm(), 1e-9);
  EXPECT_GT(r.enu_unaligned.rmse_3d_m, 10.0);
}

TEST(Ate, Sim3RecoversAKnownScaleAndSe3DoesNot) {
  const Trajectory gt = curvy(500, 0.1);
  Similarity shrink;
  shrink.scale = 0.8;
  const Trajectory est = transformed(gt, shrink);
  const EvalResult sim3 = evaluate(gt, est, with_align(AlignMode::sim3));
  EXPECT_NEAR(sim3.alignment.scale, 1.25, 1e-12);
  EXPECT_LT(sim3.ate_translation_m.max, 1e-9);
  const EvalResult se3 = evaluate(gt, est, with_align(AlignMode::se3));
  EXPECT_EQ(se3.alignment.scale, 1.0);
  EXPECT_GT(se3.ate_translation_m.rmse, 1.0);
}

TEST(Ate, PropertyRandomlyTransformedCopiesAlignToZero) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Trajectory gt;  // a random walk
    StampedPose p;
    for (int i = 0; i < 100; ++i) {
      p.time = kStart.add_ns(i * 50 * kMs);
      p.position += Eigen::Vector3d(n(rng), n(rng), n(rng));
      p.orientation = Eigen::Quaterniond(so3::exp(Eigen::Vector3d(n(rng), n(rng), n(rng))));
      gt.poses.push_back(p);
    }
    Similarity s;
    s.rotation = so3::exp(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    s.translation = 1000.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const EvalResult se3 = evaluate(gt, transformed(gt, s), with_align(AlignMode::se3));
    EXPECT_LT(se3.ate_translation_m.max, 1e-9) << trial;
    EXPECT_LT(se3.ate_rotation_deg.max, 1e-7) << trial;
    s.scale = std::exp(n(rng));
    const EvalResult sim3 = evaluate(gt, transformed(gt, s), with_align(AlignMode::sim3));
    EXPECT_LT(sim3.ate_translation_m.max, 1e-9) << trial;
  }
}

// A straight line along x, one pose per 0.125 m (exact in binary, so the path sums are too).
Trajectory straight_line(int count, double scale) {
  Trajectory t;
  for (int i = 0; i < count; ++i) {
    StampedPose p;
    p.time = kStart.add_ns(i * 10 * kMs);
    p.position = Eigen::Vector3d(scale * 0.125 * i, 0.0, 0.0);
    t.poses.push_back(p);
  }
  return t;
}

TEST(Rpe, OnePercentScaleErrorIsOneCentimetrePerMetre) {
  const Trajectory gt = straight_line(1701, 1.0);  // 212.5 m
  const Trajectory est = straight_line(1701, 1.01);
  for (AlignMode mode : {AlignMode::none, AlignMode::se3}) {
    const EvalResult r = evaluate(gt, est, with_align(mode));
    ASSERT_EQ(r.rpe.size(), 3u);
    const double expected[3] = {0.01, 0.1, 1.0};
    const size_t pairs[3] = {211, 20, 1};  // boundaries every 8, 80, 800 poses after the first
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(r.rpe[k].pairs, pairs[k]) << to_string(mode) << " delta " << r.rpe[k].delta_m;
      EXPECT_NEAR(r.rpe[k].translation_m.rmse, expected[k], 1e-9);
      EXPECT_NEAR(r.rpe[k].translation_m.max, expected[k], 1e-9);
      EXPECT_NEAR(r.rpe[k].translation_m.mean, expected[k], 1e-9);
      EXPECT_LT(r.rpe[k].rotation_deg.max, 1e-7);
    }
  }
  // Sim3 takes the scale error out.
  const EvalResult sim3 = evaluate(gt, est, with_align(AlignMode::sim3));
  EXPECT_NEAR(sim3.alignment.scale, 1.0 / 1.01, 1e-12);
  EXPECT_LT(sim3.rpe[0].translation_m.max, 1e-9);
}

TEST(Rpe, HeadingDriftShowsAsRotationError) {
  const Trajectory gt = straight_line(161, 1.0);  // 20 m
  Trajectory est = gt;
  for (StampedPose& p : est.poses) {  // 1 degree of heading per metre travelled
    p.orientation = Eigen::AngleAxisd(p.position.x() * M_PI / 180.0, Eigen::Vector3d::UnitZ());
  }
  std::vector<Eigen::Isometry3d> g, e;
  for (size_t i = 0; i < gt.poses.size(); ++i) {
    g.push_back(gt.poses[i].pose());
    e.push_back(est.poses[i].pose());
  }
  const RpeResult r = relative_pose_error(g, e, 1.0);
  EXPECT_EQ(r.pairs, 19u);
  EXPECT_NEAR(r.rotation_deg.rmse, 1.0, 1e-9);
  EXPECT_NEAR(r.rotation_deg.max, 1.0, 1e-9);
  // Positions are right but the body frames are not, so the relative translation, seen from
  // the estimate's turned pose i, is off by 2 sin(yaw_i / 2): the first pair starts at 1 m.
  EXPECT_NEAR(r.translation_m.min, 2.0 * std::sin(0.5 * M_PI / 180.0), 1e-9);
}

TEST(Rpe, SegmentsFollowEvoPathRule) {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 13; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.3 * i, 0, 0);
    poses.push_back(T);
  }
  // Path 0.3 per step: it reaches 1 m at the 4th step after each boundary.
  const auto pairs = segment_pairs_by_path(poses, 1.0);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], std::make_pair(size_t{4}, size_t{8}));
  EXPECT_EQ(pairs[1], std::make_pair(size_t{8}, size_t{12}));
}

TEST(Rpe, DeltaLongerThanTheTrajectoryIsSkipped) {
  const Trajectory gt = straight_line(100, 1.0);  // 12.4 m
  const EvalResult r = evaluate(gt, gt, with_align(AlignMode::none));
  EXPECT_GT(r.rpe[0].pairs, 0u);
  EXPECT_EQ(r.rpe[1].pairs, 0u);  // 10 m: only one boundary fits
  EXPECT_EQ(r.rpe[2].pairs, 0u);
  EXPECT_NEAR(r.gt_path_length_m, 12.375, 1e-12);
}

TEST(Coverage, CountsMatchedPosesAndTime) {
  // Ground truth at 100 Hz over [0, 10] s and [15, 20] s; estimate at 10 Hz over [0, 20] s.
  Trajectory gt, est;
  for (int i = 0; i <= 2000; ++i) {
    if (i > 1000 && i < 1500) continue;
    gt.poses.push_back(curvy_pose(i * 0.01));
  }
  for (int i = 0; i <= 200; ++i) est.poses.push_back(curvy_pose(i * 0.1));
  const EvalResult r = evaluate(gt, est, with_align(AlignMode::se3));
  // Matched: 0..10 s (101 poses) and 15..20 s (51 poses).
  EXPECT_EQ(r.matched, 152u);
  EXPECT_EQ(r.coverage.estimate_poses, 201u);
  EXPECT_NEAR(r.coverage.count_fraction, 152.0 / 201.0, 1e-15);
  EXPECT_NEAR(r.coverage.estimate_span_s, 20.0, 1e-12);
  EXPECT_NEAR(r.coverage.matched_span_s, 15.0, 1e-9);
  EXPECT_NEAR(r.coverage.time_fraction, 0.75, 1e-9);
  EXPECT_LT(r.ate_translation_m.max, 1e-9);
}

TEST(Origins, SameTrajectoryAgainstOriginsFiveHundredMetresApartEvaluatesToZero) {
  const geo::Geodetic a{31.0256, 121.442, 12.0};
  const geo::Geodetic b = geo::EnuFrame(a).to_geodetic(Eigen::Vector3d(300.0, -400.0, 5.0));
  Trajectory gt = curvy(600, 0.1);
  gt.enu_origin = a;
  const Trajectory est = express_at_origin(gt, b);
  // Written against B, the numbers differ by hundreds of metres...
  EXPECT_GT((est.poses[0].position - gt.poses[0].position).norm(), 400.0);
  const EvalResult r = evaluate(gt, est, with_align(AlignMode::none));
  EXPECT_EQ(r.origin_handling, OriginHandling::reexpressed);
  // ...and evaluate to zero once brought back.
  EXPECT_LT(r.ate_translation_m.max, 1e-8);
  EXPECT_LT(r.ate_rotation_deg.max, 1e-8);
  EXPECT_LT(r.enu_unaligned.horizontal_rmse_m, 1e-8);
}

TEST(Origins, OneSidedOriginIsAssumedSame) {
  Trajectory gt = curvy(50, 0.1);
  const Trajectory est = gt;
  gt.enu_origin = geo::Geodetic{31.0, 121.0, 0.0};
  EXPECT_EQ(evaluate(gt, est, with_align(AlignMode::none)).origin_handling,
            OriginHandling::assumed);
}

TEST(Evaluate, NoMatchIsAnError) {
  const Trajectory gt = curvy(50, 0.1);
  Trajectory est = gt;
  for (StampedPose& p : est.poses) p.time = p.time.add_ns(3600LL * Time::kNsPerSecond);
  EXPECT_THROW(evaluate(gt, est, EvalOptions{}), Error);
}

}  // namespace
}  // namespace livgo::eval
