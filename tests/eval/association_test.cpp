#include "eval/association.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace livgo::eval {
namespace {

constexpr int64_t kMs = 1'000'000;
const Time kStart = Time::from_ns(1400000000LL * Time::kNsPerSecond);

// Constant velocity and constant yaw rate: linear interpolation and slerp are exact on it.
StampedPose uniform_motion(Time t) {
  const double s = diff_seconds(t, kStart);
  StampedPose p;
  p.time = t;
  p.position = Eigen::Vector3d(2.0 * s, -1.0 * s, 0.5 * s + 10.0);
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * s, Eigen::Vector3d::UnitZ()));
  return p;
}

std::vector<StampedPose> sampled(int64_t first_ns, int64_t step_ns, int count) {
  std::vector<StampedPose> poses;
  for (int i = 0; i < count; ++i)
    poses.push_back(uniform_motion(kStart.add_ns(first_ns + i * step_ns)));
  return poses;
}

TEST(Association, TenHertzOffsetByThreeMsInterpolatesHundredHertzGroundTruth) {
  const auto gt = sampled(0, 10 * kMs, 1001);         // 10 s at 100 Hz
  const auto est = sampled(3 * kMs, 100 * kMs, 100);  // 10 Hz, 3 ms after the GT stamps
  const MatchedPoses m = associate(gt, est, AssociationOptions{});
  ASSERT_EQ(m.size(), est.size());
  EXPECT_EQ(m.interpolated, est.size());
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(m.times[i], est[i].time);
    EXPECT_LT((m.gt[i].translation() - est[i].position).norm(), 1e-12);
    EXPECT_LT(Eigen::Quaterniond(m.gt[i].linear()).angularDistance(est[i].orientation), 1e-12);
  }
}

TEST(Association, NearestPoseWouldBeThreeMsStale) {
  // Why interpolation: evo's nearest-stamp rule would report 3 ms of motion as error.
  const auto gt = sampled(0, 10 * kMs, 11);
  const auto sample = ground_truth_at(gt, kStart.add_ns(3 * kMs), AssociationOptions{});
  ASSERT_TRUE(sample);
  const double stale = (gt[0].position - uniform_motion(kStart.add_ns(3 * kMs)).position).norm();
  EXPECT_GT(stale, 0.006);
  EXPECT_LT((sample->pose.translation() - uniform_motion(kStart.add_ns(3 * kMs)).position).norm(),
            1e-12);
}

TEST(Association, ExactStampIsUsedAsIs) {
  const auto gt = sampled(0, 10 * kMs, 3);
  const auto sample = ground_truth_at(gt, gt[1].time, AssociationOptions{});
  ASSERT_TRUE(sample);
  EXPECT_FALSE(sample->interpolated);
  EXPECT_EQ(sample->pose.translation(), gt[1].position);
}

TEST(Association, EndsUseTheNearestPoseWithinMaxDt) {
  const auto gt = sampled(0, 10 * kMs, 3);  // 0, 10, 20 ms
  const AssociationOptions options;
  const auto before = ground_truth_at(gt, kStart.add_ns(-4 * kMs), options);
  ASSERT_TRUE(before);
  EXPECT_FALSE(before->interpolated);
  EXPECT_EQ(before->pose.translation(), gt[0].position);
  const auto after = ground_truth_at(gt, kStart.add_ns(30 * kMs), options);  // exactly max_dt
  ASSERT_TRUE(after);
  EXPECT_EQ(after->pose.translation(), gt[2].position);
  EXPECT_FALSE(ground_truth_at(gt, kStart.add_ns(-11 * kMs), options));
  EXPECT_FALSE(ground_truth_at(gt, kStart.add_ns(31 * kMs), options));
}

TEST(Association, GapsAreNotBridged) {
  std::vector<StampedPose> gt = sampled(0, 10 * kMs, 2);                  // 0, 10 ms
  for (const auto& p : sampled(500 * kMs, 10 * kMs, 2)) gt.push_back(p);  // 500, 510 ms
  const AssociationOptions options;
  EXPECT_FALSE(ground_truth_at(gt, kStart.add_ns(250 * kMs), options));     // inside the gap
  const auto edge = ground_truth_at(gt, kStart.add_ns(15 * kMs), options);  // 5 ms past 10 ms
  ASSERT_TRUE(edge);
  EXPECT_FALSE(edge->interpolated);
  EXPECT_EQ(edge->pose.translation(), gt[1].position);
}

TEST(Association, MaxDtIsConfigurable) {
  const auto gt = sampled(0, 100 * kMs, 11);
  const auto est = sampled(50 * kMs, 100 * kMs, 10);  // midway between GT stamps
  EXPECT_EQ(associate(gt, est, AssociationOptions{0.01}).size(), 0u);
  const MatchedPoses m = associate(gt, est, AssociationOptions{0.05});
  EXPECT_EQ(m.size(), 10u);
  EXPECT_EQ(m.interpolated, 10u);
}

TEST(Association, KeepsEstimateIndices) {
  const auto gt = sampled(0, 10 * kMs, 101);           // 0 .. 1 s
  const auto est = sampled(-500 * kMs, 250 * kMs, 8);  // -0.5 .. 1.25 s
  const MatchedPoses m = associate(gt, est, AssociationOptions{});
  EXPECT_EQ(m.est_index, (std::vector<size_t>{2, 3, 4, 5, 6}));
}

}  // namespace
}  // namespace livgo::eval
