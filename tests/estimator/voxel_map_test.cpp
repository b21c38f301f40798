#include "estimator/lidar/voxel_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace livgo::lidar {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d isotropic(double sigma) { return sigma * sigma * Eigen::Matrix3d::Identity(); }

Eigen::Vector3d gaussian3(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::min(1.0, std::fabs(a.normalized().dot(b.normalized())));
  return std::acos(c) * 180.0 / kPi;
}

// z = 0.1 x + 2 over x in [1, 5], y in [-2, 2]: z in [2.1, 2.5], inside one layer of 1 m root
// voxels. (A noisy plane that crosses a voxel boundary is truncated there, which biases both
// sides' fits by about a millimetre near the boundary.)
struct TiltedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d(-0.1, 0.0, 1.0).normalized();
  Eigen::Vector3d at(double x, double y) const { return {x, y, 0.1 * x + 2.0}; }
};

// ---- 1. A noisy plane is recovered to sub-millimetre distance -------------------------------

TEST(VoxelMap, NoisyPlaneMatchesTrueDistanceAndNormal) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  // The plane centre error is sigma / sqrt(N): 1 cm noise needs thousands of points per voxel
  // for a 1 mm check, so the cap is raised and refits thinned to keep the test fast.
  o.max_points_per_voxel = 8000;
  o.refit_every = 500;
  VoxelMap map(o);

  const TiltedPlane plane;
  const double sigma = 0.01;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(1.0, 5.0);
  std::uniform_real_distribution<double> uy(-2.0, 2.0);
  std::vector<MapPoint> points;
  for (int i = 0; i < 96000; ++i) {  // 6000 per root voxel
    points.push_back({plane.at(ux(rng), uy(rng)) + gaussian3(rng, sigma), isotropic(sigma)});
  }
  map.insert(points);
  // 16 roots hold the patch; noise across the patch's edges adds thin slivers next to them.
  EXPECT_GE(map.plane_count(), 16u);

  // Queries near the root voxel centres (where the planes' centres are): there the error is
  // the centre's, not the tilt's times the lever arm.
  const double offset = 0.015;
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  int matched = 0;
  for (double cx = 1.5; cx <= 4.5; cx += 1.0) {
    for (double cy = -1.5; cy <= 1.5; cy += 1.0) {
      const Eigen::Vector3d q = plane.at(cx + jitter(rng), cy + jitter(rng)) + offset * plane.normal;
      const auto m = map.match(q, isotropic(sigma));
      ASSERT_TRUE(m.has_value()) << q.transpose();
      ASSERT_NE(m->plane, nullptr);
      ++matched;
      const double sign = m->plane->normal.dot(plane.normal) > 0.0 ? 1.0 : -1.0;
      EXPECT_NEAR(sign * m->distance, offset, 1e-3) << q.transpose();
      EXPECT_LT(angle_deg(m->plane->normal, plane.normal), 1.0);
      EXPECT_NEAR(m->plane->normal.norm(), 1.0, 1e-12);
      EXPECT_NEAR(m->distance, m->plane->normal.dot(q - m->plane->center), 1e-12);
      EXPECT_GT(m->variance, sigma * sigma);  // at least the query point's own variance
      EXPECT_EQ(m->layer, 0);                 // a plane never splits
    }
  }
  EXPECT_EQ(matched, 16);

  // Far off the plane: outside the gate (0.2 m, same root voxel) and in empty voxels (1 m).
  for (const double off : {0.2, -0.2, 1.0, -1.0}) {
    for (const double x : {1.2, 2.5, 3.1, 4.9}) {
      const Eigen::Vector3d q = plane.at(x, 0.5 * x) + off * plane.normal;
      EXPECT_FALSE(map.match(q, isotropic(sigma)).has_value()) << off << " " << x;
    }
  }
}

// ---- 2. A corner splits into a wall plane and a floor plane ---------------------------------

// Wall x = 0.3 and floor z = 0.3 in the root voxel [0, 1)^3. The layer-1 cell [0, 0.5)^3 holds
// both, so it takes layer 2 to separate them near the corner.
std::vector<MapPoint> corner_points(double sigma) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.01, 0.99);
  std::vector<MapPoint> points;
  for (int i = 0; i < 3000; ++i) {
    points.push_back({Eigen::Vector3d(0.3, u(rng), u(rng)) + gaussian3(rng, sigma),
                      isotropic(sigma)});
    points.push_back({Eigen::Vector3d(u(rng), u(rng), 0.3) + gaussian3(rng, sigma),
                      isotropic(sigma)});
  }
  std::shuffle(points.begin(), points.end(), rng);
  return points;
}

VoxelMapOptions corner_options(int max_layer) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.max_layer = max_layer;
  o.planar_threshold = 0.001;  // the mixed cells have smallest eigenvalues of ~0.003 and up
  return o;
}

TEST(VoxelMap, OctreeSplitSeparatesWallAndFloor) {
  const double sigma = 0.002;
  VoxelMap map(corner_options(2));
  map.insert(corner_points(sigma));
  EXPECT_EQ(map.root_voxel_count(), 1u);
  EXPECT_GE(map.plane_count(), 2u);

  const double off = 0.003;
  for (const double y : {0.2, 0.7}) {
    for (const double z : {0.6, 0.8, 0.1}) {  // z = 0.1: the layer-2 cell next to the corner
      const auto m = map.match({0.3 + off, y, z}, isotropic(sigma));
      ASSERT_TRUE(m.has_value()) << "wall y=" << y << " z=" << z;
      EXPECT_LT(angle_deg(m->plane->normal, Eigen::Vector3d::UnitX()), 2.0);
      EXPECT_NEAR(std::fabs(m->distance), off, 1e-3);
      EXPECT_EQ(m->layer, z < 0.25 ? 2 : 1);
    }
    for (const double x : {0.6, 0.8, 0.1}) {
      const auto m = map.match({x, y, 0.3 + off}, isotropic(sigma));
      ASSERT_TRUE(m.has_value()) << "floor x=" << x << " y=" << y;
      EXPECT_LT(angle_deg(m->plane->normal, Eigen::Vector3d::UnitZ()), 2.0);
      EXPECT_NEAR(std::fabs(m->distance), off, 1e-3);
      EXPECT_EQ(m->layer, x < 0.25 ? 2 : 1);
    }
  }

  // Without the octree the root holds both surfaces: no plane, so not both can match.
  VoxelMap flat(corner_options(0));
  flat.insert(corner_points(sigma));
  const auto wall = flat.match({0.3 + off, 0.5, 0.8}, isotropic(sigma));
  const auto floor = flat.match({0.8, 0.5, 0.3 + off}, isotropic(sigma));
  EXPECT_FALSE(wall.has_value() && floor.has_value());
  EXPECT_EQ(flat.plane_count(), 0u);
}

// A wall and a floor meeting at an edge along y near a corner of a 1 m root voxel, two octree
// layers: the root and its 0.5 m child on the edge are thick enough to split, and the 0.25 m
// leaves on the edge hold both surfaces (smallest eigenvalue about 0.0026 m^2). Under
// FAST-LIVO2's one threshold for all layers (scale 1) such a leaf passes as a plane across the
// corner, tilted at random along the edge, which gives the point-to-plane update information
// along y that the geometry does not have. With the threshold scaled per layer it is no plane.
int corner_chamfer_matches(double layer_scale) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.max_layer = 2;
  o.planar_threshold = 0.01;
  o.planar_threshold_layer_scale = layer_scale;
  VoxelMap map(o);
  const double sigma = 0.005, edge = 0.02;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> along(0.0, 1.0), across(edge, 1.0);
  std::vector<MapPoint> points;
  for (int i = 0; i < 20000; ++i) {
    points.push_back({Eigen::Vector3d(edge, along(rng), across(rng)) + gaussian3(rng, sigma),
                      isotropic(sigma)});
    points.push_back({Eigen::Vector3d(across(rng), along(rng), edge) + gaussian3(rng, sigma),
                      isotropic(sigma)});
  }
  map.insert(points);
  int chamfers = 0;
  for (double y = 0.05; y < 1.0; y += 0.05) {
    for (const double d : {0.02, 0.05, 0.1, 0.2}) {
      for (const Eigen::Vector3d& q : {Eigen::Vector3d(edge, y, edge + d),
                                       Eigen::Vector3d(edge + d, y, edge)}) {
        const auto m = map.match(q, isotropic(sigma));
        if (m && angle_deg(m->plane->normal, Eigen::Vector3d::UnitX()) > 20.0 &&
            angle_deg(m->plane->normal, Eigen::Vector3d::UnitZ()) > 20.0) {
          ++chamfers;
        }
      }
    }
  }
  return chamfers;
}

TEST(VoxelMap, NoLeafOnACornerIsAPlane) {
  EXPECT_EQ(corner_chamfer_matches(VoxelMapOptions{}.planar_threshold_layer_scale), 0);
  const int fixed = corner_chamfer_matches(1.0);
  EXPECT_GT(fixed, 5) << "the case the scaling is for";
}

// ---- 3. The plane covariance matches Monte Carlo --------------------------------------------

double relative_error(const Eigen::Matrix3d& sample, const Eigen::Matrix3d& predicted) {
  return (sample - predicted).norm() / predicted.norm();
}

TEST(VoxelMap, PlaneCovarianceMatchesMonteCarlo) {
  std::mt19937 rng(3);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Vector3d e1 = normal.unitOrthogonal();
  const Eigen::Vector3d e2 = normal.cross(e1);
  const Eigen::Vector3d origin(1.0, 2.0, 3.0);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::uniform_real_distribution<double> s(0.003, 0.01);

  std::vector<MapPoint> truth;
  std::vector<Eigen::Matrix3d> chol;
  for (int i = 0; i < 30; ++i) {
    // Anisotropic, correlated, different per point.
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(r, c) = (r == c ? s(rng) : 0.4 * u(rng) * 0.01);
    const Eigen::Matrix3d C = A * A.transpose();
    truth.push_back({origin + u(rng) * e1 + u(rng) * e2, C});
    chol.push_back(C.llt().matrixL());
  }
  const PlaneFit predicted = fit_plane(truth);
  ASSERT_TRUE(predicted.valid);
  EXPECT_LT(angle_deg(predicted.normal, normal), 1e-6);
  EXPECT_LT(predicted.eigenvalues(0), 1e-20);
  EXPECT_LE(predicted.eigenvalues(0), predicted.eigenvalues(1));
  EXPECT_LE(predicted.eigenvalues(1), predicted.eigenvalues(2));

  const int trials = 2000;
  std::vector<Eigen::Matrix<double, 6, 1>> samples;
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int t = 0; t < trials; ++t) {
    std::vector<MapPoint> noisy = truth;
    for (size_t i = 0; i < noisy.size(); ++i) {
      noisy[i].position += chol[i] * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    }
    const PlaneFit f = fit_plane(noisy);
    ASSERT_TRUE(f.valid);
    Eigen::Matrix<double, 6, 1> x;
    x << (f.normal.dot(predicted.normal) < 0.0 ? -f.normal : f.normal), f.center;
    samples.push_back(x);
    mean += x;
  }
  mean /= trials;
  Eigen::Matrix<double, 6, 6> sample_cov = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& x : samples) sample_cov += (x - mean) * (x - mean).transpose();
  sample_cov /= trials - 1;

  const Eigen::Matrix<double, 6, 6>& P = predicted.covariance;
  EXPECT_LT(relative_error(sample_cov.topLeftCorner<3, 3>(), P.topLeftCorner<3, 3>()), 0.15);
  EXPECT_LT(relative_error(sample_cov.bottomRightCorner<3, 3>(), P.bottomRightCorner<3, 3>()),
            0.15);
  // The normal stays unit: no variance along itself.
  const Eigen::Matrix3d Pnn = P.topLeftCorner<3, 3>();
  EXPECT_LT((Pnn * predicted.normal).norm(), 1e-9 * Pnn.norm());
  EXPECT_LT((P - P.transpose()).norm(), 1e-12 * P.norm());
}

TEST(VoxelMap, DegenerateFitsAreInvalid) {
  EXPECT_FALSE(fit_plane({}).valid);
  std::vector<MapPoint> line;
  for (int i = 0; i < 10; ++i) line.push_back({Eigen::Vector3d(0.1 * i, 0.0, 0.0), isotropic(0.01)});
  EXPECT_FALSE(fit_plane(line).valid);
}

// ---- 4. LiDAR point covariance ---------------------------------------------------------------

void check_point_covariance(const Eigen::Vector3d& p) {
  const double range_sigma = 0.02;
  const double bearing_sigma = 0.002;
  const Eigen::Matrix3d C = lidar_point_covariance(p, range_sigma, bearing_sigma);
  const Eigen::Vector3d d = p.normalized();
  const Eigen::Vector3d a = d.unitOrthogonal();
  const Eigen::Vector3d b = d.cross(a);
  const double across = p.norm() * bearing_sigma;
  EXPECT_NEAR(std::sqrt(d.dot(C * d)), range_sigma, 1e-12);
  EXPECT_NEAR(std::sqrt(a.dot(C * a)), across, 1e-12);
  EXPECT_NEAR(std::sqrt(b.dot(C * b)), across, 1e-12);
  EXPECT_NEAR(a.dot(C * d), 0.0, 1e-15);
  EXPECT_NEAR(a.dot(C * b), 0.0, 1e-15);
  EXPECT_LT((C - C.transpose()).norm(), 1e-18);

  // The same from simulated range and bearing noise.
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix3d sample = Eigen::Matrix3d::Zero();
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    const Eigen::Vector3d axis = bearing_sigma * (n01(rng) * a + n01(rng) * b);
    const Eigen::Vector3d ray = Eigen::AngleAxisd(axis.norm(), axis.normalized()) * d;
    const Eigen::Vector3d e = (p.norm() + range_sigma * n01(rng)) * ray - p;
    sample += e * e.transpose();
  }
  sample /= trials;
  EXPECT_LT((sample - C).norm() / C.norm(), 0.05);
}

TEST(VoxelMap, LidarPointCovarianceAlongAndAcrossTheRay) {
  check_point_covariance({3.0, 4.0, 12.0});
  check_point_covariance({5.0, 0.0, 0.0});  // no z: calcBodyCov's basis divides by it
  check_point_covariance({-0.3, 20.0, -1.0});
  EXPECT_TRUE(lidar_point_covariance(Eigen::Vector3d::Zero(), 0.02, 0.002)
                  .isApprox(isotropic(0.02)));
}

// ---- 5. Sliding map and memory bound ---------------------------------------------------------

std::vector<MapPoint> floor_patch(const Eigen::Vector3d& corner, double size, int count,
                                  std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, size);
  std::normal_distribution<double> n(0.0, 0.002);
  std::vector<MapPoint> points;
  for (int i = 0; i < count; ++i) {
    points.push_back({corner + Eigen::Vector3d(u(rng), u(rng), n(rng)), isotropic(0.002)});
  }
  return points;
}

TEST(VoxelMap, RemoveFarFromDropsOnlyFarVoxels) {
  VoxelMap map(VoxelMapOptions{});  // 0.5 m voxels, 200 m radius
  std::mt19937 rng(1);
  map.insert(floor_patch({0.05, 0.05, 0.2}, 0.9, 2000, rng));     // 4 roots near the origin
  map.insert(floor_patch({500.05, 0.05, 0.2}, 0.4, 500, rng));    // 1 root far away
  map.insert(floor_patch({0.05, 150.05, 0.2}, 0.4, 500, rng));    // 1 root inside the radius
  ASSERT_EQ(map.root_voxel_count(), 6u);
  const Eigen::Matrix3d cov = isotropic(0.002);
  ASSERT_TRUE(map.match({500.2, 0.2, 0.201}, cov).has_value());

  EXPECT_EQ(map.remove_far_from(Eigen::Vector3d::Zero()), 1u);
  EXPECT_EQ(map.root_voxel_count(), 5u);
  EXPECT_FALSE(map.match({500.2, 0.2, 0.201}, cov).has_value());
  EXPECT_TRUE(map.match({0.3, 0.3, 0.201}, cov).has_value());
  EXPECT_TRUE(map.match({0.2, 150.2, 0.201}, cov).has_value());
  EXPECT_EQ(map.remove_far_from(Eigen::Vector3d::Zero()), 0u);  // nothing left to drop

  EXPECT_EQ(map.remove_far_from({0.0, 300.0, 0.0}), 4u);  // 150 m root stays, origin goes
  EXPECT_EQ(map.root_voxel_count(), 1u);
}

TEST(VoxelMap, PointCountIsBoundedPerVoxel) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.max_points_per_voxel = 50;
  VoxelMap map(o);
  std::mt19937 rng(2);
  const std::vector<MapPoint> points = floor_patch({0.1, 0.1, 0.5}, 0.8, 500, rng);
  for (size_t i = 0; i < points.size(); ++i) {
    map.insert({points[i]});
    if (i + 1 < 50) {
      EXPECT_EQ(map.point_count(), i + 1);
    } else {
      EXPECT_LE(map.point_count(), 50u) << i;
    }
  }
  map.insert(points);
  EXPECT_LE(map.point_count(), 50u);
  EXPECT_EQ(map.root_voxel_count(), 1u);
  EXPECT_EQ(map.plane_count(), 1u);  // the frozen plane stays usable
  EXPECT_TRUE(map.match({0.5, 0.5, 0.502}, isotropic(0.002)).has_value());
}

// ---- Matching near voxel faces and plane edges ----------------------------------------------

TEST(VoxelMap, MatchLooksAcrossANearFace) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.max_points_per_voxel = 1000;  // fit all points: the plane's extent reaches 0.37 m past x = 1
  VoxelMap map(o);
  std::mt19937 rng(8);
  map.insert(floor_patch({0.01, 0.01, 0.5}, 0.98, 400, rng));  // fills root [0, 1)^3 only
  ASSERT_EQ(map.root_voxel_count(), 1u);
  const Eigen::Matrix3d cov = isotropic(0.002);
  // Root [1, 2) is empty; from within a quarter voxel of its face the plane next door is used.
  const auto near = map.match({1.1, 0.5, 0.501}, cov);
  ASSERT_TRUE(near.has_value());
  EXPECT_LT(angle_deg(near->plane->normal, Eigen::Vector3d::UnitZ()), 2.0);
  EXPECT_FALSE(map.match({1.3, 0.5, 0.501}, cov).has_value());   // farther than a quarter
  EXPECT_TRUE(map.match({0.5, -0.1, 0.501}, cov).has_value());   // same across the y face
  EXPECT_FALSE(map.match({0.5, 0.5, 1.1}, cov).has_value());     // and z, but off the plane

  // Negative coordinates floor to their own voxel, not into root 0.
  map.insert(floor_patch({-0.99, -0.99, -0.5}, 0.98, 400, rng));
  EXPECT_EQ(map.root_voxel_count(), 2u);
  const auto negative = map.match({-0.5, -0.5, -0.499}, cov);
  ASSERT_TRUE(negative.has_value());
  EXPECT_NEAR(negative->plane->center.z(), -0.5, 0.002);
  // Truncation toward zero would make (-1, 1) a single voxel.
  map.insert(floor_patch({-0.4, 5.01, 5.5}, 0.8, 100, rng));
  EXPECT_EQ(map.root_voxel_count(), 4u);
}

TEST(VoxelMap, FaceNeighboursCanBeOnlyAFallback) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.neighbours_always = false;
  VoxelMap map(o);
  std::mt19937 rng(10);
  map.insert(floor_patch({0.01, 0.01, 0.5}, 0.98, 400, rng));
  map.insert(floor_patch({1.01, 0.01, 0.52}, 0.98, 400, rng));  // a 2 cm step at x = 1
  // The own root has an acceptable plane: it is used, although the neighbour's fits better.
  const auto m = map.match({1.1, 0.5, 0.501}, isotropic(0.02));
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->plane->center.z(), 0.52, 0.002);
  // Without a plane in the own root, the neighbour's is found.
  VoxelMap lone(o);
  lone.insert(floor_patch({0.01, 0.01, 0.5}, 0.98, 400, rng));
  const auto fallback = lone.match({1.1, 0.5, 0.501}, isotropic(0.02));
  ASSERT_TRUE(fallback.has_value());
  EXPECT_NEAR(fallback->plane->center.z(), 0.5, 0.002);
}

TEST(VoxelMap, MatchPicksTheMostLikelyPlane) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  ASSERT_TRUE(o.neighbours_always);  // the default
  VoxelMap map(o);
  std::mt19937 rng(10);
  map.insert(floor_patch({0.01, 0.01, 0.5}, 0.98, 400, rng));
  map.insert(floor_patch({1.01, 0.01, 0.52}, 0.98, 400, rng));  // a 2 cm step at x = 1
  ASSERT_EQ(map.root_voxel_count(), 2u);
  // With a loose query both planes pass the gate; the query lies in the upper voxel's root
  // (searched first) but 1 mm from the lower plane.
  const auto m = map.match({1.1, 0.5, 0.501}, isotropic(0.02));
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->plane->center.z(), 0.5, 0.002);
  EXPECT_NEAR(std::fabs(m->distance), 0.001, 0.001);
  // The own voxel's plane wins where it is the closer one.
  const auto own = map.match({1.1, 0.5, 0.519}, isotropic(0.02));
  ASSERT_TRUE(own.has_value());
  EXPECT_NEAR(own->plane->center.z(), 0.52, 0.002);
}

TEST(VoxelMap, MatchStaysWithinThePlanesExtent) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  o.min_spread_ratio = 0.0;  // the strip is 9x longer than wide: let it be a plane here
  VoxelMap map(o);
  // A 10 cm wide strip along y: a plane, but only known near x = 0.5.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0.45, 0.55);
  std::uniform_real_distribution<double> uy(0.05, 0.95);
  std::normal_distribution<double> n(0.0, 0.002);
  std::vector<MapPoint> strip;
  for (int i = 0; i < 40; ++i) {
    strip.push_back({Eigen::Vector3d(ux(rng), uy(rng), 0.5 + n(rng)), isotropic(0.002)});
  }
  map.insert(strip);
  ASSERT_EQ(map.plane_count(), 1u);
  const Eigen::Matrix3d cov = isotropic(0.002);
  EXPECT_TRUE(map.match({0.52, 0.9, 0.501}, cov).has_value());
  // Within 3 sqrt(l2) of the centre (FAST-LIVO2's disc) but 4 strip widths off to the side.
  EXPECT_FALSE(map.match({0.9, 0.5, 0.501}, cov).has_value());
}

TEST(VoxelMap, SingleScanRingMakesNoPlane) {
  // One ring of a spinning LiDAR crossing a voxel: a thin arc of points on the ground. Any
  // "plane" through it has an arbitrary tilt; it must wait for more (2-D) coverage.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.003);
  std::vector<MapPoint> ring;
  for (int i = 0; i < 40; ++i) {
    const double a = 0.02 * i;
    ring.push_back({Eigen::Vector3d(0.1 + 0.8 * a, 0.5 + 0.05 * a * a + n(rng), 0.2 + n(rng)),
                    isotropic(0.003)});
  }
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  VoxelMap strict(o);
  strict.insert(ring);
  EXPECT_EQ(strict.plane_count(), 0u);
  o.min_spread_ratio = 0.0;
  VoxelMap loose(o);
  loose.insert(ring);
  EXPECT_EQ(loose.plane_count(), 1u);
  // Once a second ring 0.3 m away fills the voxel in two dimensions, it is a plane.
  std::vector<MapPoint> second = ring;
  for (auto& p : second) p.position.y() += 0.3;
  strict.insert(second);
  EXPECT_EQ(strict.plane_count(), 1u);
}

// ---- 6. Empty map and non-finite input ----------------------------------------------------

TEST(VoxelMap, EmptyMapAndNaN) {
  VoxelMap map(VoxelMapOptions{});
  const Eigen::Matrix3d cov = isotropic(0.01);
  EXPECT_FALSE(map.match(Eigen::Vector3d(1, 2, 3), cov).has_value());
  map.insert({});
  EXPECT_EQ(map.root_voxel_count(), 0u);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  map.insert({{Eigen::Vector3d(nan, 0, 0), cov},
              {Eigen::Vector3d(0, inf, 0), cov},
              {Eigen::Vector3d(1e300, 0, 0), cov},  // finite but beyond any voxel key
              {Eigen::Vector3d(0, 0, 0), Eigen::Matrix3d::Constant(nan)}});
  EXPECT_EQ(map.root_voxel_count(), 0u);
  EXPECT_EQ(map.point_count(), 0u);

  std::mt19937 rng(4);
  map.insert(floor_patch({0.05, 0.05, 0.2}, 0.4, 100, rng));
  ASSERT_TRUE(map.match({0.25, 0.25, 0.2}, isotropic(0.002)).has_value());
  EXPECT_FALSE(map.match({nan, 0.25, 0.2}, isotropic(0.002)).has_value());
  EXPECT_FALSE(map.match({0.25, 0.25, 0.2}, Eigen::Matrix3d::Constant(nan)).has_value());
  EXPECT_EQ(map.remove_far_from({nan, 0, 0}), 0u);
}

// ---- 7. Options ------------------------------------------------------------------------------

TEST(VoxelMapOptions, BindReadsWritesAndRejects) {
  const VoxelMapOptions o =
      Config::from_string("voxel_map:\n  voxel_size: 1.0\n  max_layer: 3\n", "test.yaml")
          .get<VoxelMapOptions>("voxel_map");
  EXPECT_EQ(o.voxel_size, 1.0);
  EXPECT_EQ(o.max_layer, 3);
  EXPECT_EQ(o.layer_min_points, VoxelMapOptions{}.layer_min_points);
  EXPECT_EQ(o.max_points_per_voxel, 50);

  const VoxelMapOptions lists =
      Config::from_string("voxel_map:\n  layer_min_points: [3, 4]\n  sigma_gate: 2.5\n", "t.yaml")
          .get<VoxelMapOptions>("voxel_map");
  EXPECT_EQ(lists.layer_min_points, (std::vector<int>{3, 4}));
  EXPECT_EQ(lists.sigma_gate, 2.5);

  // What `config show` writes reads back to the same values.
  VoxelMapOptions written = lists;
  written.refit_every = 7;
  ConfigWriter writer;
  writer.add("voxel_map", written);
  const VoxelMapOptions reread =
      Config::from_string(writer.yaml(), "shown.yaml").get<VoxelMapOptions>("voxel_map");
  EXPECT_EQ(reread.layer_min_points, (std::vector<int>{3, 4}));
  EXPECT_EQ(reread.refit_every, 7);
  EXPECT_EQ(reread.sigma_gate, 2.5);

  EXPECT_THROW(Config::from_string("voxel_map:\n  voxel_sise: 1.0\n", "test.yaml")
                   .get<VoxelMapOptions>("voxel_map"),
               Error);
  EXPECT_THROW(Config::from_string("voxel_map:\n  layer_min_points: [3, 4.5]\n", "test.yaml")
                   .get<VoxelMapOptions>("voxel_map"),
               Error);
}

TEST(VoxelMapOptions, ConstructorRejectsUnusableOptions) {
  VoxelMapOptions o;
  o.voxel_size = 0.0;
  EXPECT_THROW(VoxelMap{o}, Error);
  o = VoxelMapOptions{};
  o.layer_min_points.clear();
  EXPECT_THROW(VoxelMap{o}, Error);
  o = VoxelMapOptions{};
  o.max_layer = -1;
  EXPECT_THROW(VoxelMap{o}, Error);
  o = VoxelMapOptions{};
  o.planar_threshold_layer_scale = 0.0;
  EXPECT_THROW(VoxelMap{o}, Error);
  o = VoxelMapOptions{};
  o.laid_position_sigma_max_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(VoxelMap{o}, Error);
  o.laid_position_sigma_max_m = -1.0;  // no cap
  EXPECT_NO_THROW(VoxelMap{o});
  EXPECT_NO_THROW(VoxelMap{VoxelMapOptions{}});
}

// The pose covariance a laid point inherits: capped along its own axes, the small axes kept.
TEST(VoxelMap, CapCovarianceClampsOnlyTheLargeAxes) {
  const Eigen::Matrix3d axes =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d variances(4.0, 1e-4, 2.5e-3);  // 2 m (a corridor's axis), 1 cm, 5 cm
  const Eigen::Matrix3d covariance = axes * variances.asDiagonal() * axes.transpose();

  EXPECT_TRUE(cap_covariance(covariance, -1.0).isApprox(covariance, 1e-15));
  const Eigen::Matrix3d capped = cap_covariance(covariance, 0.02);
  const Eigen::Vector3d expected(4e-4, 1e-4, 4e-4);
  EXPECT_TRUE(capped.isApprox(axes * expected.asDiagonal() * axes.transpose(), 1e-12)) << capped;
  // A cap above every sigma leaves it as it was; a cap of 0 removes it.
  EXPECT_TRUE(cap_covariance(covariance, 3.0).isApprox(covariance, 1e-12));
  EXPECT_LT(cap_covariance(covariance, 0.0).norm(), 1e-15);
}

}  // namespace
}  // namespace livgo::lidar
