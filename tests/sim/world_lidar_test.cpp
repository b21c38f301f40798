#include <gtest/gtest.h>

#include <cmath>

#include "core/lie.hpp"
#include "sim/lidar_simulator.hpp"
#include "sim/world.hpp"

namespace livgo::sim {
namespace {

// A 40 m square of ground at z = 0 and one 10 x 6 x 8 m building centred at (15, 0).
World make_world() {
  World world;
  const int ground = world.add_material({Texture::checker, 0.5, 0.4, 1.0});
  const int wall = world.add_material({Texture::bricks, 0.6, 0.3, 0.4});
  world.add_ground(-40, -40, 40, 40, 0.0, ground);
  world.add_box({15, 0, 0}, {10, 6, 8}, 0.0, wall);
  world.commit();
  return world;
}

// Distance of p to the nearest surface of make_world().
double surface_distance(const Eigen::Vector3d& p) {
  double d = std::abs(p.z());
  const Eigen::Vector3d lo(10, -3, 0), hi(20, 3, 8);
  const Eigen::Vector3d outside = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  const Eigen::Vector3d inside = (lo - p).cwiseMax(p - hi);
  const double box = outside.norm() > 0 ? outside.norm() : -inside.maxCoeff();
  return std::min(d, std::abs(box));
}

TEST(World, CastHitsGroundAndBoxInDoublePrecision) {
  const World world = make_world();
  EXPECT_EQ(world.num_triangles(), 2u + 12u);
  Hit hit = world.cast({0, 0, 1.5}, {0.3, 0.1, -1}, 0.1, 100);
  ASSERT_TRUE(hit.valid());
  EXPECT_NEAR(hit.point.z(), 0.0, 1e-9);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
  hit = world.cast({0, 0, 2}, {1, 0, 0}, 0.1, 100);
  ASSERT_TRUE(hit.valid());
  EXPECT_NEAR(hit.distance, 10.0, 1e-9);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
  EXPECT_FALSE(world.cast({0, 0, 2}, {0, 0, 1}, 0.1, 100).valid());
  EXPECT_TRUE(world.occluded({0, 0, 2}, {30, 0, 2}));
  EXPECT_FALSE(world.occluded({0, 0, 2}, {0, 30, 2}));
}

TEST(World, TexturesVaryExceptPlain) {
  World world;
  const int plain = world.add_material({Texture::plain, 0.5, 0.4, 1.0});
  const int checker = world.add_material({Texture::checker, 0.5, 0.4, 1.0});
  world.add_ground(-10, -10, 0, 10, 0.0, plain);
  world.add_ground(0, -10, 10, 10, 0.0, checker);
  world.commit();
  double lo = 1, hi = 0;
  for (double x = 0.25; x < 5; x += 0.5) {
    const double a = world.albedo(world.cast({x, 0.25, 1}, {0, 0, -1}, 0.1, 10));
    lo = std::min(lo, a), hi = std::max(hi, a);
    EXPECT_DOUBLE_EQ(world.albedo(world.cast({-x, 0.25, 1}, {0, 0, -1}, 0.1, 10)), 0.5);
  }
  EXPECT_GT(hi - lo, 0.3);
}

Eigen::Isometry3d moving_pose(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::exp(Eigen::Vector3d(0.05 * std::sin(3 * t), 0.1 * t, 0.8 * t));
  T.translation() = Eigen::Vector3d(2.0 * t, 0.5 * std::sin(t), 1.5);
  return T;
}

void expect_points_on_surfaces(LidarSimOptions options) {
  options.enable_noise = false;
  LidarSimulator lidar(options, 7);
  const World world = make_world();
  for (int k = 0; k < 3; ++k) {
    const double t0 = k * lidar.period();
    const LidarScan scan = lidar.scan(t0, Time::from_seconds(100 + t0), moving_pose, world);
    ASSERT_GT(scan.points.size(), static_cast<size_t>(lidar.points_per_scan() / 4));
    double worst = 0;
    float last = -1;
    for (const auto& p : scan.points) {
      EXPECT_GE(p.time_offset, last);
      last = p.time_offset;
      ASSERT_LT(p.time_offset, lidar.period());
      // The point in the world through the exact pose at its own firing time.
      const Eigen::Vector3d w = moving_pose(t0 + p.time_offset) * Eigen::Vector3d(p.x, p.y, p.z);
      worst = std::max(worst, surface_distance(w));
    }
    EXPECT_LT(worst, 1e-3) << "scan " << k;
  }
}

TEST(LidarSimulator, LivoxPointsLieOnSurfacesAtTheirOwnTime) {
  expect_points_on_surfaces(LidarSimOptions{});
}

TEST(LidarSimulator, SpinningPointsLieOnSurfacesAtTheirOwnTime) {
  LidarSimOptions options;
  options.pattern = LidarPattern::spinning;
  expect_points_on_surfaces(options);
}

TEST(LidarSimulator, LivoxFieldOfViewAndNonRepetition) {
  LidarSimOptions options;
  options.enable_noise = false;
  LidarSimulator lidar(options, 1);
  World world;
  const int m = world.add_material({});
  world.add_box({30, 0, -50}, {1, 200, 100}, 0.0, m);  // a wall 29.5 m ahead fills the view
  world.commit();
  const auto pose = [](double) { return Eigen::Isometry3d::Identity(); };
  const LidarScan a = lidar.scan(0.0, Time(), pose, world);
  const LidarScan b = lidar.scan(0.1, Time(), pose, world);
  EXPECT_EQ(a.points.size(), 24000u);
  double max_az = 0, max_el = 0;
  for (const auto& p : a.points) {
    max_az = std::max(max_az, std::abs(std::atan2(p.y, p.x)) * 180 / M_PI);
    max_el = std::max(max_el, std::abs(std::atan2(p.z, std::hypot(p.x, p.y))) * 180 / M_PI);
  }
  EXPECT_NEAR(max_az, 35.2, 0.5);
  EXPECT_NEAR(max_el, 38.6, 0.5);
  EXPECT_NE(a.points[0].y, b.points[0].y);  // the next scan samples other directions
}

// The truth's degeneracy label: a wall with the ground pins two directions and leaves the one
// along the wall free; a corner of two walls pins all three.
TEST(LidarSimulator, ScanGeometryFindsTheDirectionNothingPins) {
  LidarSimOptions options;
  options.enable_noise = false;
  World wall_only, corner;
  for (World* w : {&wall_only, &corner}) {
    const int m = w->add_material({});
    w->add_ground(-100, -100, 100, 100, 0.0, m);
    w->add_box({10, 0, 0}, {1, 200, 30}, 0.0, m);  // a wall 9.5 m ahead, along y
  }
  corner.add_box({0, 6, 0}, {200, 1, 30}, 0.0, corner.add_material({}));  // and one along x
  wall_only.commit();
  corner.commit();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = so3::exp(Eigen::Vector3d(0, 0, 0.5));  // looking between the two walls
  pose.translation() = Eigen::Vector3d(0, 0, 1.5);
  ScanGeometry wall_geometry, corner_geometry;
  LidarSimulator a(options, 1), b(options, 1);
  a.scan(0.0, Time(), [&](double) { return pose; }, wall_only, &wall_geometry);
  b.scan(0.0, Time(), [&](double) { return pose; }, corner, &corner_geometry);
  ASSERT_GT(wall_geometry.returns, 10000);
  EXPECT_LT(wall_geometry.weakest().share, 1e-9);
  EXPECT_NEAR(std::abs(wall_geometry.weakest().direction.y()), 1.0, 1e-6);
  EXPECT_GT(corner_geometry.weakest().share, 0.05);
  EXPECT_EQ(ScanGeometry{}.weakest().share, 0.0);
}

TEST(LidarSimulator, RangeNoiseHasConfiguredSpread) {
  LidarSimOptions options;
  LidarSimulator lidar(options, 3);
  World world;
  const int m = world.add_material({});
  world.add_box({20.5, 0, -50}, {1, 200, 100}, 0.0, m);
  world.commit();
  const LidarScan scan =
      lidar.scan(0.0, Time(), [](double) { return Eigen::Isometry3d::Identity(); }, world);
  double sum = 0, sum2 = 0;
  for (const auto& p : scan.points) {
    const Eigen::Vector3d d(p.x, p.y, p.z);
    const double err = d.norm() - 20.0 / (d.x() / d.norm());
    sum += err, sum2 += err * err;
  }
  const double n = static_cast<double>(scan.points.size());
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.02, 0.002);
}

}  // namespace
}  // namespace livgo::sim
