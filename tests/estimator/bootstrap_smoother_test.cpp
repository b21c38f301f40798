// The span-before-the-georeference smoother: where the odometry's variance does not grow the
// correction is one constant (the end's), where it grows the correction follows the GNSS.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimator/fusion/bootstrap_smoother.hpp"

namespace livgo::fusion {
namespace {

// 10 Hz nodes over `seconds`; the variance grows by `growth(t)` m^2 per node.
template <typename Growth>
std::vector<SpanNode> nodes_over(double seconds, Growth growth) {
  std::vector<SpanNode> nodes;
  for (int k = 0; k * 0.1 <= seconds + 1e-9; ++k) {
    SpanNode n;
    n.t_s = 100.0 + 0.1 * k;
    n.drift_variance = Eigen::Vector3d::Constant(growth(0.1 * k));
    nodes.push_back(n);
  }
  return nodes;
}

// One GNSS fix per node whose misfit is `truth(t)` plus noise of `sigma`.
template <typename Truth>
std::vector<SpanFix> fixes_on(const std::vector<SpanNode>& nodes, Truth truth, double sigma,
                              unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<SpanFix> fixes;
  for (const auto& node : nodes) {
    SpanFix f;
    f.t_s = node.t_s + 0.01;  // GNSS epochs are not on the frame times
    f.misfit = truth(node.t_s - 100.0) + Eigen::Vector3d(n(rng), n(rng), n(rng));
    f.variance = Eigen::Vector3d::Constant(sigma * sigma);
    fixes.push_back(f);
  }
  return fixes;
}

const Eigen::Vector3d kEnd(0.2, -0.1, 0.05);

// The fixes below are the truth plus 0.1 m of white noise, no slow error.
SpanSmootherOptions white_fixes() {
  SpanSmootherOptions o;
  o.fix_noise_m = 0.1;
  o.fix_bias_walk_m_per_sqrt_s = -1.0;
  return o;
}
const SpanSmootherOptions kWhiteFixes = white_fixes();

TEST(BootstrapSmoother, NoGrowthMeansOneConstantCorrection) {
  const auto nodes = nodes_over(10.0, [](double) { return 0.0; });
  const auto fixes = fixes_on(
      nodes, [](double t) { return Eigen::Vector3d(0.1 * t, 0.0, 0.0); }, 0.3, 1);
  const auto c = smooth_span_corrections(nodes, fixes, kEnd, 1e-8, 0.05);
  ASSERT_EQ(c.size(), nodes.size());
  for (const auto& v : c) EXPECT_LT((v - kEnd).norm(), 1e-3) << v.transpose();
}

TEST(BootstrapSmoother, DeadReckoningFollowsTheGnss) {
  // Variance growing by 0.001 m^2 per frame (0.3 m over 10 s); the truth drifts by a metre.
  const auto nodes = nodes_over(10.0, [](double) { return 0.001; });
  auto truth = [](double t) { return Eigen::Vector3d(0.01 * t * t, -0.05 * t, 0.0); };
  const auto fixes = fixes_on(nodes, truth, 0.1, 2);
  const Eigen::Vector3d end = truth(10.0);
  const auto c = smooth_span_corrections(nodes, fixes, end, 1e-4, 0.05, kWhiteFixes);
  double sum = 0.0;
  for (size_t k = 0; k < nodes.size(); ++k) {
    sum += (c[k] - truth(nodes[k].t_s - 100.0)).squaredNorm();
  }
  // Averaging the 0.1 m noise over the neighbouring fixes: well under the noise.
  EXPECT_LT(std::sqrt(sum / static_cast<double>(nodes.size())), 0.06);
  EXPECT_LT((c.back() - end).norm(), 0.02);
}

TEST(BootstrapSmoother, OnlyTheWeakPartMoves) {
  // Dead reckoning for 5 s, then the LiDAR holds: the second half keeps the end's correction.
  const auto nodes = nodes_over(10.0, [](double t) { return t < 5.0 ? 0.01 : 0.0; });
  auto truth = [](double t) { return Eigen::Vector3d(t < 5.0 ? 0.5 - 0.1 * t : 0.0, 0.0, 0.0); };
  const auto fixes = fixes_on(nodes, truth, 0.1, 3);
  const auto c = smooth_span_corrections(nodes, fixes, Eigen::Vector3d::Zero(), 1e-6, 0.05, kWhiteFixes);
  for (size_t k = 0; k < nodes.size(); ++k) {
    const double t = nodes[k].t_s - 100.0;
    if (t > 5.05) {
      EXPECT_LT(c[k].norm(), 1e-3) << t;
    } else if (t < 2.0) {
      EXPECT_NEAR(c[k].x(), 0.5 - 0.1 * t, 0.12) << t;
    }
  }
}

// The odometry dead-reckons with a wobble (the open field's flat ground: 0.5 m over 1.5 s); the
// GNSS-only positions are off by a slow error (decimetres, moving by centimetres over the
// span) with 2 cm from epoch to epoch, and report the filter's metre-level sigma. The span
// must follow the GNSS's shape, not average its fixes over seconds.
double wobble_rms(const SpanSmootherOptions& options) {
  const auto nodes = nodes_over(14.0, [](double) { return 0.01; });
  auto wobble = [](double t) {
    return Eigen::Vector3d(0.5 * std::sin(2.0 * M_PI * t / 3.0), 0.3 * std::cos(2.0 * M_PI * t / 4.0), 0.0);
  };
  auto slow = [](double t) { return Eigen::Vector3d(0.4 + 0.003 * t, -0.3, 0.2 - 0.002 * t); };
  auto fixes = fixes_on(nodes, [&](double t) { return Eigen::Vector3d(wobble(t) + slow(t)); }, 0.02, 4);
  for (auto& f : fixes) f.variance = Eigen::Vector3d(2.5, 2.5, 16.0);
  const auto c = smooth_span_corrections(nodes, fixes, wobble(14.0), 1e-4, 0.05, options);
  double sum = 0.0;
  for (size_t k = 0; k < nodes.size(); ++k) {
    sum += (c[k] - wobble(nodes[k].t_s - 100.0)).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(nodes.size()));
}

TEST(BootstrapSmoother, ASlowGnssErrorLetsTheSpanFollowTheGnsssShape) {
  EXPECT_LT(wobble_rms(SpanSmootherOptions{}), 0.06);
  // Each fix white at its own sigma (the first version): the wobble stays.
  SpanSmootherOptions white;
  white.fix_bias_walk_m_per_sqrt_s = -1.0;
  EXPECT_GT(wobble_rms(white), 0.15);
}

TEST(BootstrapSmoother, AFixWhoseVarianceJumpsFreesTheSlowError) {
  // The GNSS filter re-initialises at 5 s: its error jumps by a metre and its variance grows.
  // The odometry is right (the true correction is 0) but weak enough to follow a jump.
  const auto nodes = nodes_over(10.0, [](double) { return 0.01; });
  auto fixes = fixes_on(
      nodes, [](double t) { return Eigen::Vector3d(t < 5.0 ? 1.0 : 0.0, 0.0, 0.0); }, 0.02, 5);
  for (auto& f : fixes) f.variance = Eigen::Vector3d::Constant(f.t_s < 105.0 ? 0.5 : 4.0);
  const auto c = smooth_span_corrections(nodes, fixes, Eigen::Vector3d::Zero(), 1e-6, 0.05);
  // Within the fixes' 2 cm noise and the slow error's level at the end; the metre stays out.
  for (size_t k = 0; k < nodes.size(); ++k) EXPECT_LT(c[k].x(), 0.15) << nodes[k].t_s;
}

// The urban drive's launch: the odometry holds its variance (the LiDAR claims centimetres, at
// `information` m^-2) but reads the distance 2.5 % short while it accelerates along x for 10 s;
// the GNSS-only positions see the true shape to a few centimetres. Returns the error of the
// start's correction (standing still: the true correction is 0, the end's is 1.25 m).
double launch_start_error(const SpanSmootherOptions& options, double information) {
  auto nodes = nodes_over(12.0, [](double) { return 0.0; });
  auto true_x = [](double t) { return t < 2.0 ? 0.0 : 0.5 * 1.0 * (t - 2.0) * (t - 2.0); };
  const double short_by = 0.025;
  for (size_t k = 0; k < nodes.size(); ++k) {
    nodes[k].lidar_information = information;
    if (k == 0) continue;
    const double t0 = nodes[k - 1].t_s - 100.0, t1 = nodes[k].t_s - 100.0;
    nodes[k].displacement.x() = (1.0 - short_by) * (true_x(t1) - true_x(t0));
  }
  // The correction (truth - odometry) is short_by * true_x(t); the end is joined to it.
  auto truth = [&](double t) { return Eigen::Vector3d(short_by * true_x(t), 0.0, 0.0); };
  auto fixes = fixes_on(nodes, truth, 0.02, 6);
  for (auto& f : fixes) f.variance = Eigen::Vector3d::Constant(1.0);
  const auto c = smooth_span_corrections(nodes, fixes, truth(12.0), 1e-4, 0.05, options);
  return std::abs(c.front().x() - truth(0.0).x());
}

TEST(BootstrapSmoother, AScaleErrorOfTheOdometryIsReadFromTheFixesWhereTheLidarIsWeak) {
  // Most of it: the scale error is free only as the distance grows (0.11 m stays).
  EXPECT_LT(launch_start_error(SpanSmootherOptions{}, 3000.0), 0.15);
  SpanSmootherOptions no_scale;
  no_scale.odometry_scale_walk_per_sqrt_m = 0.0;
  EXPECT_GT(launch_start_error(no_scale, 3000.0), 1.0);  // the whole 1.25 m stays
  // A strong LiDAR keeps its scale: the fixes' trend is then read as their own slow error.
  EXPECT_GT(launch_start_error(SpanSmootherOptions{}, 1e5), 1.0);
}

TEST(BootstrapSmoother, FixesAwayFromEveryFrameAreIgnored) {
  const auto nodes = nodes_over(2.0, [](double) { return 1.0; });
  SpanFix far;
  far.t_s = 50.0;  // long before the span
  far.misfit = Eigen::Vector3d(10, 10, 10);
  far.variance = Eigen::Vector3d::Constant(1e-4);
  const auto c = smooth_span_corrections(nodes, {far}, kEnd, 1e-8, 0.05);
  for (const auto& v : c) EXPECT_LT((v - kEnd).norm(), 1e-4);
  EXPECT_TRUE(smooth_span_corrections({}, {far}, kEnd, 1e-8, 0.05).empty());
}

}  // namespace
}  // namespace livgo::fusion
