// LiDAR stages: preprocessing, undistortion, the point-to-plane model (numerical Jacobian),
// the degeneracy measure and registration on synthetic geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "core/lie.hpp"
#include "estimator/lidar/degeneracy.hpp"
#include "estimator/lidar/point_to_plane.hpp"
#include "estimator/lidar/preprocess.hpp"
#include "estimator/lidar/registration.hpp"
#include "estimator/lidar/start_motion.hpp"
#include "estimator/lidar/undistortion.hpp"
#include "tests/estimator/esikf_test_support.hpp"

namespace livgo::lidar {
namespace {

TEST(Preprocess, DropsNaNBlindAndFarAndKeepsTimes) {
  LidarScan scan;
  scan.start = Time::from_ns(1000);
  scan.points.push_back({NAN, 0.f, 0.f, 1.f, 0.01f, 0, 0});
  scan.points.push_back({0.1f, 0.f, 0.f, 1.f, 0.02f, 0, 0});   // blind
  scan.points.push_back({500.f, 0.f, 0.f, 1.f, 0.03f, 0, 0});  // too far
  scan.points.push_back({5.f, 1.f, 0.f, 7.f, 0.05f, 0, 0});
  scan.points.push_back({5.f, -1.f, 0.f, 8.f, 0.04f, 0, 0});
  PreprocessOptions o;
  o.downsample_voxel_m = 0.0;
  PreprocessStats stats;
  const auto out = preprocess(scan, o, &stats);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(stats.non_finite, 1u);
  EXPECT_EQ(stats.out_of_range, 2u);
  EXPECT_FLOAT_EQ(out[0].time_offset_s, 0.04f);  // sorted by time
  EXPECT_FLOAT_EQ(out[0].intensity, 8.f);
}

TEST(Preprocess, AllNaNScanGivesNothing) {
  LidarScan scan;
  for (int i = 0; i < 100; ++i) scan.points.push_back({NAN, NAN, NAN, 0.f, 0.f, 0, 0});
  EXPECT_TRUE(preprocess(scan, PreprocessOptions{}).empty());
}

TEST(Preprocess, VoxelDownsampleKeepsOneRealPointPerVoxel) {
  std::vector<ScanPoint> pts;
  for (int i = 0; i < 10; ++i) pts.push_back({Eigen::Vector3d(0.05 * i, 0.1, 0.1), 0.001 * i, 0.f});
  pts.push_back({Eigen::Vector3d(3.1, 0.1, 0.1), 0.5, 0.f});
  const auto out = voxel_downsample(pts, 1.0);
  ASSERT_EQ(out.size(), 2u);
  // A real input point with its own time, and the survivors stay in input (time) order.
  bool found = false;
  for (const auto& p : pts) found = found || (p.position == out[0].position && p.time_offset_s == out[0].time_offset_s);
  EXPECT_TRUE(found);
  EXPECT_LT(out[0].time_offset_s, out[1].time_offset_s);
}

TEST(Preprocess, DownsampleChoiceDoesNotFavourTheVoxelCentre) {
  // Nearest-to-centre selection snaps every scan to the same sensor-frame pattern (the
  // stand-still bias, see preprocess.hpp). Over many voxels holding a uniform spread of
  // returns, the kept ones must be spread like the input, not bunched at the centres.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> positions;
  for (int v = 0; v < 400; ++v)
    for (int k = 0; k < 20; ++k) positions.emplace_back(v + u(rng), u(rng), u(rng));
  PreprocessOptions o;
  o.downsample_voxel_m = 1.0;
  const std::vector<size_t> keep = select_indices(positions, o, Eigen::Vector3d::Zero());
  ASSERT_EQ(keep.size(), 400u);
  double mean_distance = 0.0;
  for (size_t i : keep) {
    const Eigen::Vector3d p = positions[i];
    const Eigen::Vector3d centre(std::floor(p.x()) + 0.5, 0.5, 0.5);
    mean_distance += (p - centre).norm() / keep.size();
  }
  // Uniform in a unit cube: mean distance to the centre 0.48; nearest of 20: about 0.2.
  EXPECT_GT(mean_distance, 0.42);
  EXPECT_LT(mean_distance, 0.54);
  // A shifted grid gives another choice (the estimator shifts it every scan).
  const std::vector<size_t> shifted =
      select_indices(positions, o, random_grid_offset(1, o.downsample_voxel_m));
  EXPECT_NE(keep, shifted);
  const Eigen::Vector3d offset = random_grid_offset(7, 0.4);
  EXPECT_TRUE((offset.array() >= 0.0).all() && (offset.array() < 0.4).all());
}

TEST(Undistortion, MovesPointsToScanEndExactlyForConstantMotion) {
  const Eigen::Vector3d w(0.0, 0.0, 1.0), v(2.0, 0.5, 0.0);
  Eigen::Isometry3d imu_T_lidar = Eigen::Isometry3d::Identity();
  imu_T_lidar.linear() = so3::exp(Eigen::Vector3d(0.0, 0.1, 0.0));
  imu_T_lidar.translation() = Eigen::Vector3d(0.1, 0.0, -0.05);
  const Time start = Time::from_ns(0);
  auto pose = [&](double t) { return std::make_pair(Eigen::Matrix3d(so3::exp(w * t)), Eigen::Vector3d(v * t)); };
  std::vector<MotionSample> motion;
  for (int i = 0; i < 20; ++i) {
    MotionSample m;
    m.t = Time::from_ns(i * 5000000LL);
    std::tie(m.R, m.p) = pose(i * 0.005);
    m.v = v;
    m.gyro = w;
    motion.push_back(m);
  }
  const double t_end = 0.1;
  const auto [R_end, p_end] = pose(t_end);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<ScanPoint> points;
  std::vector<Eigen::Vector3d> world;
  for (int i = 0; i < 100; ++i) {
    const double t = 0.001 * i;
    const Eigen::Vector3d P(u(rng), u(rng), u(rng));
    const auto [R, p] = pose(t);
    const Eigen::Vector3d p_imu = R.transpose() * (P - p);
    points.push_back({imu_T_lidar.inverse() * p_imu, t, 0.f});
    world.push_back(P);
  }
  const auto out = undistort(points, start, motion, R_end, p_end, imu_T_lidar);
  ASSERT_EQ(out.size(), points.size());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_LT((R_end * out[i] + p_end - world[i]).norm(), 1e-9) << i;
  }
}

// A map of three perpendicular planes around the origin (a room corner, extended).
VoxelMap corner_map(double noise, std::mt19937& rng) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  VoxelMap map(o);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<MapPoint> pts;
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * std::max(noise * noise, 1e-6);
  for (double a = -4.95; a < 5.0; a += 0.1) {
    for (double b = -4.95; b < 5.0; b += 0.1) {
      pts.push_back({Eigen::Vector3d(a, b, -2.0 + n(rng)), cov});   // floor
      pts.push_back({Eigen::Vector3d(5.0 + n(rng), a, b), cov});    // wall x
      pts.push_back({Eigen::Vector3d(a, 5.0 + n(rng), b), cov});    // wall y
    }
  }
  map.insert(pts);
  return map;
}

// n points on each of the corner's three planes, in a body frame at the map's origin.
std::vector<Eigen::Vector3d> corner_scan(int n, std::mt19937& rng) {
  std::vector<Eigen::Vector3d> body;
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < n; ++i) {
    body.push_back(Eigen::Vector3d(u(rng), u(rng), -2.0));
    body.push_back(Eigen::Vector3d(5.0, u(rng), u(rng)));
    body.push_back(Eigen::Vector3d(u(rng), 5.0, u(rng)));
  }
  return body;
}

// Every column of lin (the model linearised at x) against central differences of the residual.
void expect_jacobian_matches_numerical(PointToPlaneModel& model, const esikf::State& x,
                                       const esikf::Linearization& lin) {
  const double h = 1e-6;
  for (size_t c = 0; c < lin.columns.size(); ++c) {
    esikf::ErrorVector e = esikf::ErrorVector::Zero();
    e[lin.columns[c]] = h;
    esikf::Linearization plus, minus;
    model.linearize(esikf::boxplus(x, e), false, plus);
    model.linearize(esikf::boxplus(x, -e), false, minus);
    // residual = z - h(x): dh/dd = -dr/dd.
    const Eigen::VectorXd numeric = -(plus.residual - minus.residual) / (2 * h);
    EXPECT_LT((lin.jacobian.col(static_cast<Eigen::Index>(c)) - numeric).cwiseAbs().maxCoeff(), 1e-6)
        << "column " << c;
  }
}

// The Jacobian against central differences, without and with the map offset as a state (then
// the rows see p - m: nine columns, and a common shift of position and offset changes no
// residual).
TEST(PointToPlane, JacobianMatchesNumerical) {
  std::mt19937 rng(6);
  const VoxelMap map = corner_map(0.0, rng);
  const std::vector<Eigen::Vector3d> body = corner_scan(60, rng);
  std::vector<Eigen::Matrix3d> cov(body.size(), Eigen::Matrix3d::Identity() * 1e-4);
  for (const bool with_offset : {false, true}) {
    SCOPED_TRACE(with_offset ? "map offset a state" : "no map offset");
    esikf::State x;
    x.R = so3::exp(Eigen::Vector3d(0.01, -0.01, 0.02));
    if (with_offset) x.map_offset = Eigen::Vector3d(12.0, -7.0, 3.0);
    x.p = x.map_offset + Eigen::Vector3d(0.03, -0.02, 0.01);
    PointToPlaneModel model(map, body, cov, esikf::Covariance::Identity() * 1e-4,
                            PointToPlaneOptions{}, with_offset);
    esikf::Linearization lin;
    ASSERT_TRUE(model.linearize(x, true, lin));
    ASSERT_GT(lin.rows(), 100);
    ASSERT_EQ(lin.columns.size(), with_offset ? 9u : 6u);
    if (with_offset) {
      EXPECT_EQ(lin.columns[6], esikf::idx::map_offset);
    }
    expect_jacobian_matches_numerical(model, x, lin);
    EXPECT_TRUE((lin.variance.array() > 0).all());
    if (!with_offset) continue;
    esikf::State shifted = x;
    shifted.p += Eigen::Vector3d(0.5, -0.4, 0.3);
    shifted.map_offset += Eigen::Vector3d(0.5, -0.4, 0.3);
    esikf::Linearization same;
    ASSERT_TRUE(model.linearize(shifted, false, same));
    EXPECT_LT((same.residual - lin.residual).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// With shared_plane_errors the rows are the same, grouped by plane: every row of a group has its
// plane's normal (the position Jacobian), and the plane's part of the independent variance
// moves into the group's shared error exactly (U_k Sigma_g U_k^T).
TEST(PointToPlane, SharedPlaneErrorsGroupRowsByPlane) {
  std::mt19937 rng(8);
  const VoxelMap map = corner_map(0.01, rng);
  const std::vector<Eigen::Vector3d> body = corner_scan(1000, rng);
  std::vector<Eigen::Matrix3d> cov(body.size(), Eigen::Matrix3d::Identity() * 1e-4);
  esikf::State x;
  x.p = Eigen::Vector3d(0.02, -0.01, 0.01);
  PointToPlaneOptions shared_options;
  shared_options.shared_plane_errors = true;
  const esikf::Covariance P0 = esikf::Covariance::Identity() * 1e-4;
  PointToPlaneModel independent(map, body, cov, P0, PointToPlaneOptions{}, false);
  PointToPlaneModel shared(map, body, cov, P0, shared_options, false);
  esikf::Linearization a, b;
  ASSERT_TRUE(independent.linearize(x, true, a));
  ASSERT_TRUE(shared.linearize(x, true, b));
  EXPECT_FALSE(a.has_shared_errors());
  ASSERT_TRUE(b.has_shared_errors());
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.residual, b.residual);
  EXPECT_EQ(a.jacobian, b.jacobian);
  const int groups = static_cast<int>(b.shared_covariance.size());
  EXPECT_GT(groups, 10);            // many leaves on three planes
  EXPECT_LT(groups, b.rows() / 5);  // and many rows per leaf
  std::vector<int> first_row(groups, -1);
  for (int k = 0; k < b.rows(); ++k) {
    const int g = b.shared_group[k];
    ASSERT_GE(g, 0);
    ASSERT_LT(g, groups);
    if (first_row[g] < 0) first_row[g] = k;
    EXPECT_EQ((b.jacobian.block<1, 3>(k, 3) - b.jacobian.block<1, 3>(first_row[g], 3)).norm(), 0.0)
        << k;
    const auto u = b.shared_sensitivity.row(k);
    const double plane_part = (u * b.shared_covariance[g] * u.transpose())(0, 0);
    EXPECT_GT(plane_part, 0.0);
    EXPECT_NEAR(a.variance[k], b.variance[k] + plane_part, 1e-12 * a.variance[k] + 1e-15) << k;
  }
  for (int g = 0; g < groups; ++g) EXPECT_GE(first_row[g], 0) << "group " << g << " unused";
}

// The weak-direction floor's hysteresis: armed by structure, raised by a fall below the floor,
// released by structure again.
TEST(PointToPlane, WeakDirectionFloorHasHysteresis) {
  PointToPlaneOptions o;
  o.min_information = 1000.0;
  auto step = [&](WeakFloorState s, double information) {
    return next_weak_floor_state(o, s, information);
  };
  EXPECT_FALSE(step({}, 1e6).armed);  // off by default
  EXPECT_DOUBLE_EQ(weak_direction_floor(o, {true, true}), 1000.0);
  o.weak_floor_hysteresis = 3.0;
  // A young map's first frames are weak because the map is: the rule is not armed yet.
  WeakFloorState s = step({}, 400.0);
  EXPECT_FALSE(s.raised);
  EXPECT_DOUBLE_EQ(weak_direction_floor(o, s), 1000.0);
  s = step(s, 2500.0);
  EXPECT_FALSE(s.armed);
  s = step(s, 3000.0);  // structure seen: armed
  EXPECT_TRUE(s.armed);
  EXPECT_FALSE(s.raised);
  s = step(s, 1500.0);  // falling toward a corridor: still the plain floor
  EXPECT_FALSE(s.raised);
  s = step(s, 900.0);  // below it: raised
  EXPECT_TRUE(s.raised);
  EXPECT_DOUBLE_EQ(weak_direction_floor(o, s), 3000.0);
  s = step(s, 1800.0);  // the axis flickering back above the plain floor: still raised
  EXPECT_TRUE(s.raised);
  s = step(s, 2999.0);
  EXPECT_TRUE(s.raised);
  s = step(s, 3000.0);  // structure is back
  EXPECT_FALSE(s.raised);
  EXPECT_TRUE(s.armed);
  o.weak_floor_hysteresis = 0.5;  // below 1 means off, never a lower floor
  EXPECT_FALSE(step({true, true}, 10.0).raised);
  EXPECT_DOUBLE_EQ(weak_direction_floor(o, {true, true}), 1000.0);
}

// A row's noise information: its normal covariance over its variance on the position block
// (rotation untouched), the map offset seeing it with the opposite sign, and a normal worse
// than a radian counted as a random direction (trace 1).
TEST(PointToPlane, PlaneNoiseInformationIsTheNormalErrorOverTheVariance) {
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(9, 9);
  const Eigen::Matrix3d small = Eigen::Vector3d(1e-4, 4e-4, 0).asDiagonal();
  add_plane_noise_information(small, 1e-3, true, info);
  EXPECT_NEAR(info(3, 3), 0.1, 1e-12);
  EXPECT_NEAR(info(4, 4), 0.4, 1e-12);
  EXPECT_NEAR(info(7, 7), 0.4, 1e-12);
  EXPECT_NEAR(info(4, 7), -0.4, 1e-12);
  EXPECT_EQ((info.topLeftCorner<3, 3>().norm()), 0.0);
  Eigen::MatrixXd capped = Eigen::MatrixXd::Zero(6, 6);
  add_plane_noise_information(Eigen::Matrix3d::Identity() * 40.0, 0.5, false, capped);
  EXPECT_NEAR((capped.block<3, 3>(3, 3).trace()), 2.0, 1e-12);  // trace 1 over variance 0.5
}

// A 20 m floor 2 m below the sensor (1 m voxels, its height waved by bump_m) and a scan of
// 300 points on it.
struct FloorScene {
  VoxelMap map;
  std::vector<Eigen::Vector3d> body;
  std::vector<Eigen::Matrix3d> cov;
};
FloorScene floor_scene(double bump_m) {
  VoxelMapOptions o;
  o.voxel_size = 1.0;
  FloorScene f{VoxelMap(o), {}, {}};
  std::vector<MapPoint> pts;
  for (double a = -9.95; a < 10.0; a += 0.1) {
    for (double b = -9.95; b < 10.0; b += 0.1) {
      pts.push_back({Eigen::Vector3d(a, b, -2.0 + bump_m * std::sin(0.7 * a) * std::cos(0.5 * b)),
                     Eigen::Matrix3d::Identity() * 1e-4});
    }
  }
  f.map.insert(pts);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (int i = 0; i < 300; ++i) f.body.push_back(Eigen::Vector3d(u(rng), u(rng), -2.0));
  f.cov.assign(f.body.size(), Eigen::Matrix3d::Identity() * 1e-4);
  return f;
}

// The weak-direction rule must drop the same pose directions with the offset's columns as
// without them (plus the offset's own null space): on a bare floor the horizontal position is
// weak; with the offset held (tiny prior) the update lands where the 6-column one does.
TEST(PointToPlane, MapOffsetKeepsTheWeakDirectionRule) {
  const FloorScene f = floor_scene(0.02);
  const VoxelMap& map = f.map;
  const std::vector<Eigen::Vector3d>& body = f.body;
  const std::vector<Eigen::Matrix3d>& cov = f.cov;
  esikf::State x0;
  x0.p = Eigen::Vector3d(0.05, -0.03, 0.04);
  esikf::Covariance P0 = esikf::Covariance::Identity() * 1e-2;
  P0.block<3, 3>(esikf::idx::map_offset, esikf::idx::map_offset) =
      Eigen::Matrix3d::Identity() * 1e-14;
  PointToPlaneOptions po;
  po.min_information = 1000.0;
  esikf::IteratedUpdateOptions uo;
  esikf::State a = x0, b = x0;
  esikf::Covariance Pa = P0, Pb = P0;
  PointToPlaneModel plain(map, body, cov, P0, po, false);
  PointToPlaneModel with_offset(map, body, cov, P0, po, true);
  const esikf::UpdateResult ra = esikf::iterated_update(a, Pa, plain, uo);
  const esikf::UpdateResult rb = esikf::iterated_update(b, Pb, with_offset, uo);
  ASSERT_TRUE(ra.applied && rb.applied);
  EXPECT_GT(ra.dropped_directions, 0);
  EXPECT_EQ(rb.dropped_directions, ra.dropped_directions + 3);
  EXPECT_LT(std::abs(a.p.z()), 0.01);  // the floor pulls the height back
  EXPECT_LT((b.p - b.map_offset - a.p).norm(), 1e-6);
  EXPECT_LT(b.map_offset.norm(), 1e-6);
}

// The model hands lidar_update.freeze_weak_motion to the update: over a bare floor the
// horizontal position is dropped, and a prior that correlates the horizontal velocity with
// the height lets the floor's height correction move that velocity unless it is frozen. With
// the map offset estimated the weak directions are those of p - m, and the freeze holds p, v
// and m along them (lio_map_offset; after the georeference the estimator turns it off).
TEST(PointToPlane, FreezeWeakMotionKeepsTheHorizontalVelocityOverAFloor) {
  const FloorScene f = floor_scene(0.0);
  esikf::State x0;
  x0.p.z() = 0.05;  // the floor says 0
  esikf::Covariance P0 = esikf::Covariance::Identity() * 1e-2;
  P0(esikf::idx::vel, esikf::idx::pos + 2) = P0(esikf::idx::pos + 2, esikf::idx::vel) = 5e-3;
  P0.block<3, 3>(esikf::idx::map_offset, esikf::idx::map_offset) =
      Eigen::Matrix3d::Identity() * 1e-14;
  auto velocity_x = [&](esikf::WeakMotionFreeze freeze, bool with_offset) {
    PointToPlaneOptions po;
    po.min_information = 1000.0;
    po.freeze_weak_motion = freeze;
    esikf::State x = x0;
    esikf::Covariance P = P0;
    PointToPlaneModel model(f.map, f.body, f.cov, P0, po, with_offset);
    const esikf::UpdateResult r =
        esikf::iterated_update(x, P, model, esikf::IteratedUpdateOptions{});
    EXPECT_TRUE(r.applied);
    EXPECT_GT(r.dropped_directions, 0);
    EXPECT_LT(std::abs(x.p.z()), 0.01);
    if (with_offset && freeze != esikf::WeakMotionFreeze::off) {
      EXPECT_NEAR(x.map_offset.x(), 0.0, 1e-9);
      EXPECT_NEAR(x.p.x(), x0.p.x(), 1e-9);
    }
    return x.v.x();
  };
  using F = esikf::WeakMotionFreeze;
  EXPECT_GT(std::abs(velocity_x(F::off, false)), 0.01);  // 0.05 m of height at 0.5 correlation
  EXPECT_NEAR(velocity_x(F::position_velocity, false), 0.0, 1e-9);
  EXPECT_NEAR(velocity_x(F::with_accel_bias, false), 0.0, 1e-9);
  EXPECT_GT(std::abs(velocity_x(F::off, true)), 0.01);
  EXPECT_NEAR(velocity_x(F::with_accel_bias, true), 0.0, 1e-9);
}

// The horizontal accelerometer-bias hold: released once the heading about gravity has
// turned by the threshold from the first update's, not by the gait's sway, not by a pitch
// that points the tracked axis up, and never re-armed.
TEST(PointToPlane, AccelBiasHoldEndsAtTheFirstTurn) {
  PointToPlaneOptions o;
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  const auto yaw = [](double deg) { return so3::exp(Eigen::Vector3d(0, 0, deg * M_PI / 180.0)); };
  const auto roll = [](double deg) { return so3::exp(Eigen::Vector3d(deg * M_PI / 180.0, 0, 0)); };
  const auto pitch = [](double deg) { return so3::exp(Eigen::Vector3d(0, deg * M_PI / 180.0, 0)); };
  EXPECT_FALSE(holds_accel_bias(o, {}));  // off by default
  EXPECT_FALSE(next_accel_bias_hold(o, {}, yaw(30), g).has_reference);
  o.hold_accel_bias_until_turn_deg = 20.0;
  AccelBiasHold h = next_accel_bias_hold(o, {}, yaw(30), g);  // the reference heading
  ASSERT_TRUE(h.has_reference);
  EXPECT_EQ(h.axis, 0);
  EXPECT_TRUE(holds_accel_bias(o, h));
  h = next_accel_bias_hold(o, h, yaw(30) * roll(8) * pitch(5), g);  // sway
  EXPECT_TRUE(holds_accel_bias(o, h));
  h = next_accel_bias_hold(o, h, yaw(30 - 19), g);
  EXPECT_TRUE(holds_accel_bias(o, h));
  h = next_accel_bias_hold(o, h, yaw(30) * pitch(-90), g);  // body x up: no heading
  EXPECT_TRUE(holds_accel_bias(o, h));
  h = next_accel_bias_hold(o, h, yaw(30 - 21), g);
  EXPECT_FALSE(holds_accel_bias(o, h));
  h = next_accel_bias_hold(o, h, yaw(30), g);  // back on the first heading: still released
  EXPECT_FALSE(holds_accel_bias(o, h));
  // A rig whose x looks up at the start tracks its most horizontal axis instead.
  const AccelBiasHold up = next_accel_bias_hold(o, {}, pitch(-85), g);
  EXPECT_NE(up.axis, 0);
}

TEST(PointToPlane, OptionsThatNoUpdateCanUseAreRejected) {
  PointToPlaneOptions o;
  EXPECT_NO_THROW(validate(o));
  for (const double deg : {-1.0, 20.0, 180.0}) {
    o.hold_accel_bias_until_turn_deg = deg;
    EXPECT_NO_THROW(validate(o)) << deg;
  }
  for (const double deg : {std::nan(""), HUGE_VAL, 181.0}) {
    o.hold_accel_bias_until_turn_deg = deg;
    EXPECT_THROW(validate(o), Error) << deg;
  }
  o = PointToPlaneOptions{};
  o.min_information = std::nan("");
  EXPECT_THROW(validate(o), Error);
  o = PointToPlaneOptions{};
  for (const double factor : {0.5, 1.0, 2.0}) {
    o.weak_floor_hysteresis = factor;
    EXPECT_NO_THROW(validate(o)) << factor;
  }
  for (const double factor : {std::nan(""), HUGE_VAL}) {
    o.weak_floor_hysteresis = factor;
    EXPECT_THROW(validate(o), Error) << factor;
  }
}

// The model hands the held directions to the update: the bias's two directions perpendicular
// to gravity, in the body frame, with or without the map offset (the estimator stops holding
// once the GNSS resolves the bias).
TEST(PointToPlane, HeldAccelBiasIsTheHorizontalPlaneInTheBody) {
  const FloorScene f = floor_scene(0.0);
  esikf::State x;
  x.R = so3::exp(Eigen::Vector3d(0.02, -0.01, 0.7));
  const esikf::Covariance P = esikf::Covariance::Identity() * 1e-2;
  for (const bool with_offset : {false, true}) {
    PointToPlaneModel model(f.map, f.body, f.cov, P, PointToPlaneOptions{}, with_offset);
    model.hold_horizontal_accel_bias(true);
    esikf::Linearization lin;
    ASSERT_TRUE(model.linearize(x, true, lin));
    ASSERT_EQ(lin.held_accel_bias.cols(), 2);
    const Eigen::Vector3d up_body = -(x.R.transpose() * x.gravity).normalized();
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(lin.held_accel_bias.col(c).norm(), 1.0, 1e-12);
      EXPECT_NEAR(lin.held_accel_bias.col(c).dot(up_body), 0.0, 1e-12);
    }
    EXPECT_NEAR(lin.held_accel_bias.col(0).dot(lin.held_accel_bias.col(1)), 0.0, 1e-12);
    model.hold_horizontal_accel_bias(false);
    ASSERT_TRUE(model.linearize(x, false, lin));
    EXPECT_EQ(lin.held_accel_bias.cols(), 0);
  }
}

// The point of the map offset: a LiDAR-held state follows an absolute fix, and the map
// follows with it, instead of the next scan pulling the state back onto the old map.
TEST(PointToPlane, WithMapOffsetAnAbsoluteFixMovesStateAndMap) {
  std::mt19937 rng(6);
  const VoxelMap map = corner_map(0.0, rng);
  const std::vector<Eigen::Vector3d> body = corner_scan(100, rng);
  std::vector<Eigen::Matrix3d> cov(body.size(), Eigen::Matrix3d::Identity() * 1e-4);
  const Eigen::Vector3d fix(0.5, -0.3, 0.2);  // the map is this far off in G
  PointToPlaneOptions po;
  po.min_information = 0.0;
  esikf::IteratedUpdateOptions uo;
  auto run = [&](bool with_offset) {
    esikf::State x;  // at the map's origin, where the scans put it
    esikf::Covariance P = esikf::Covariance::Identity() * 1e-2;
    if (with_offset) {  // as condition_on_fix leaves it: map and pose share a 1 m uncertainty
      P.block<3, 3>(esikf::idx::pos, esikf::idx::pos) = Eigen::Matrix3d::Identity() * 1.01;
      P.block<3, 3>(esikf::idx::map_offset, esikf::idx::map_offset) = Eigen::Matrix3d::Identity();
      P.block<3, 3>(esikf::idx::pos, esikf::idx::map_offset) = Eigen::Matrix3d::Identity();
      P.block<3, 3>(esikf::idx::map_offset, esikf::idx::pos) = Eigen::Matrix3d::Identity();
    } else {
      P.block<3, 3>(esikf::idx::pos, esikf::idx::pos) = Eigen::Matrix3d::Identity() * 1.01;
    }
    for (int k = 0; k < 5; ++k) {
      PointToPlaneModel scan(map, body, cov, P, po, with_offset);
      EXPECT_TRUE(esikf::iterated_update(x, P, scan, uo).applied);
      test::PositionModel gnss(fix, 0.3 * 0.3);
      esikf::iterated_update(x, P, gnss, uo);
    }
    PointToPlaneModel scan(map, body, cov, P, po, with_offset);
    esikf::iterated_update(x, P, scan, uo);
    return x;
  };
  const esikf::State held = run(false);
  const esikf::State follows = run(true);
  EXPECT_LT(held.p.norm(), 0.05) << held.p.transpose();  // the map wins, the fixes are lost
  EXPECT_LT((follows.p - fix).norm(), 0.05) << follows.p.transpose();
  EXPECT_LT((follows.p - follows.map_offset).norm(), 0.01);  // still on the map
}

TEST(Degeneracy, CorridorIsDegenerateAlongItsAxis) {
  // Normals only along y and z: nothing constrains x.
  esikf::Covariance info = esikf::Covariance::Zero();
  info.block<3, 3>(esikf::idx::pos, esikf::idx::pos) = Eigen::Vector3d(1e-3, 5e4, 8e4).asDiagonal();
  info.block<3, 3>(esikf::idx::rot, esikf::idx::rot) = Eigen::Vector3d(1e5, 2e5, 3e5).asDiagonal();
  DegeneracyOptions o;
  o.window_frames = 3;
  o.threshold = 100.0;
  DegeneracyMonitor monitor(o);
  DegeneracyMeasure d = monitor.add(info);
  EXPECT_NEAR(d.lambda_min_position, 1e-3, 1e-9);
  EXPECT_NEAR(d.lambda_min_rotation, 1e5, 1e-6);
  EXPECT_TRUE(d.degenerate);
  // A structured scene: smoothing needs the window to fill before it switches.
  info.block<3, 3>(esikf::idx::pos, esikf::idx::pos) = Eigen::Vector3d(3e4, 5e4, 8e4).asDiagonal();
  d = monitor.add(info);
  EXPECT_NEAR(d.smoothed_position, 1.5e4, 1e-2);
  EXPECT_FALSE(d.degenerate);
}

TEST(Registration, RecoversKnownOffsetOnSyntheticRoom) {
  // A box room with a pillar; the source is the same geometry seen from a moved sensor.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.005);
  std::vector<Eigen::Vector3d> target;
  for (double a = -9.9; a < 10.0; a += 0.1) {
    for (double b = -2.9; b < 3.0; b += 0.1) {
      target.push_back(Eigen::Vector3d(a, -6.0 + n(rng), b));
      target.push_back(Eigen::Vector3d(a, 8.0 + n(rng), b));
      target.push_back(Eigen::Vector3d(-10.0 + n(rng), a * 0.7, b));
      target.push_back(Eigen::Vector3d(10.0 + n(rng), a * 0.7, b));
      target.push_back(Eigen::Vector3d(a, b * 2.3, -3.0 + n(rng)));
      target.push_back(Eigen::Vector3d(2.0 + n(rng), 1.0 + a * 0.05, b));
    }
  }
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // target_T_source
  truth.linear() = so3::exp(Eigen::Vector3d(0.005, -0.004, 0.02));
  truth.translation() = Eigen::Vector3d(0.4, -0.2, 0.05);
  std::vector<Eigen::Vector3d> source;
  for (size_t i = 0; i < target.size(); i += 2) source.push_back(truth.inverse() * target[i]);
  const RegistrationResult r = register_scan(source, target, Eigen::Isometry3d::Identity(),
                                             RegistrationOptions{}, VoxelMapOptions{},
                                             PointToPlaneOptions{});
  const Eigen::Isometry3d err = truth.inverse() * r.target_T_source;
  EXPECT_LT(err.translation().norm(), 0.01);
  EXPECT_LT(so3::log(err.linear()).norm(), 1e-3);
  EXPECT_GT(r.matched, source.size() / 4);
  EXPECT_LT(r.rms_m, 0.02);
}

// A street at the odometry's 0.4 m spacing: facades along x both sides, the ground, a cross
// wall at each end; the second scan seen from 1.2 m further along (a car at 12 m/s, 10 Hz).
std::vector<Eigen::Vector3d> street_scan(bool ground_only) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Eigen::Vector3d> points;
  for (double a = -29.8; a < 30.0; a += 0.4) {
    for (double b = -19.8; b < 20.0; b += 0.4) points.push_back(Eigen::Vector3d(a, b, -2.0 + n(rng)));
    if (ground_only) continue;
    for (double h = -1.8; h < 8.0; h += 0.4) {
      points.push_back(Eigen::Vector3d(a, -8.0 + n(rng), h));
      points.push_back(Eigen::Vector3d(a, 9.0 + n(rng), h));
      if (a > -7.9 && a < 8.9) {
        points.push_back(Eigen::Vector3d(30.0 + n(rng), a, h));
        points.push_back(Eigen::Vector3d(-30.0 + n(rng), a, h));
      }
    }
  }
  return points;
}

TEST(StartMotion, TheFirstTwoScansGiveAMetreOfMotion) {
  const std::vector<Eigen::Vector3d> first = street_scan(false);
  const Eigen::Vector3d moved(1.2, 0.05, 0.0);
  std::vector<Eigen::Vector3d> second;
  for (const auto& p : first) second.push_back(p - moved);
  // The IMU's guess of a static start: no translation.
  const StartMotion m = register_start_scans(first, second, Eigen::Matrix3d::Identity(),
                                             Eigen::Vector3d::Zero(), StartMotionOptions{},
                                             VoxelMapOptions{}, PointToPlaneOptions{});
  ASSERT_TRUE(m.measured) << m.reason;
  EXPECT_LT((m.translation - moved).norm(), 0.05) << m.translation.transpose();
  EXPECT_GT(m.lambda_min_position, StartMotionOptions{}.min_information);
  // The odometry's own registration (0.5 m voxels, a 1 m prior) from the same guess does not
  // reach it: this is why the start is checked with a coarse map first.
  RegistrationOptions plain;
  const RegistrationResult r = register_scan(second, first, Eigen::Isometry3d::Identity(), plain,
                                             VoxelMapOptions{}, PointToPlaneOptions{});
  EXPECT_GT((r.target_T_source.translation() - moved).norm(), 0.2);
}

TEST(StartMotion, GroundAloneMeasuresNothing) {
  const std::vector<Eigen::Vector3d> first = street_scan(true);
  std::vector<Eigen::Vector3d> second;
  for (const auto& p : first) second.push_back(p - Eigen::Vector3d(1.2, 0.0, 0.0));
  const StartMotion m = register_start_scans(first, second, Eigen::Matrix3d::Identity(),
                                             Eigen::Vector3d::Zero(), StartMotionOptions{},
                                             VoxelMapOptions{}, PointToPlaneOptions{});
  EXPECT_FALSE(m.measured);
  EXPECT_NE(m.reason.find("weakly"), std::string::npos) << m.reason;
}

// A flight the IMU calls static (level cruise) that GNSS sees at 20 m/s north-east and
// 0.5 m/s climbing: the velocity goes along the IMU's forward axis at the GNSS's horizontal
// speed, whatever G's yaw is, and the turn ENU -> G maps the GNSS velocity onto it.
TEST(StartMotion, AGnssVelocityGoesAlongTheForwardAxis) {
  const double yaw = 1.1;  // G's heading of the IMU's x axis, unrelated to ENU's
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d gnss(20.0 / std::sqrt(2.0), 20.0 / std::sqrt(2.0), 0.5);
  StartMotionOptions o;
  const GnssStartVelocity s =
      start_velocity_from_gnss(R, Eigen::Vector3d::UnitZ(), gnss, Eigen::Vector3d::Zero(), o);
  ASSERT_TRUE(s.set) << s.reason;
  EXPECT_NEAR(s.velocity_G.head<2>().norm(), 20.0, 1e-9);
  EXPECT_NEAR(s.velocity_G.z(), 0.5, 1e-9);
  EXPECT_NEAR(std::atan2(s.velocity_G.y(), s.velocity_G.x()), yaw, 1e-9);  // pitch dropped
  EXPECT_LT((s.G_R_enu * gnss - s.velocity_G).norm(), 1e-9);
  EXPECT_NEAR((s.G_R_enu.transpose() * s.G_R_enu - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.G_R_enu.determinant(), 1.0, 1e-12);
  // Cross-track the covariance is the speed times sin(forward_sigma_deg); along it and
  // vertically velocity_sigma_mps.
  const Eigen::Vector3d along(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d across(-along.y(), along.x(), 0.0);
  const double sc = 20.0 * std::sin(o.forward_sigma_deg * M_PI / 180.0);
  EXPECT_NEAR(across.dot(s.covariance * across), std::max(sc * sc, 0.09), 1e-9);
  EXPECT_NEAR(along.dot(s.covariance * along), 0.09, 1e-9);
  EXPECT_NEAR(s.covariance(2, 2), 0.09, 1e-9);
}

TEST(StartMotion, AGnssVelocityIsNotAppliedWhereItSaysNothing) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  StartMotionOptions o;
  // Standing or slow (below gnss_min_speed_mps: the odometry catches up with that itself),
  // or climbing straight up: no heading to give.
  EXPECT_FALSE(start_velocity_from_gnss(I, up, {0.3, 0.0, 0.0}, Eigen::Vector3d::Zero(), o).set);
  EXPECT_FALSE(start_velocity_from_gnss(I, up, {1.5, 0.0, 0.0}, Eigen::Vector3d::Zero(), o).set);
  EXPECT_FALSE(start_velocity_from_gnss(I, up, {0.0, 0.1, 3.0}, Eigen::Vector3d::Zero(), o).set);
  // The odometry already moves at about the GNSS speed (it followed an accelerating start).
  const GnssStartVelocity moving =
      start_velocity_from_gnss(I, up, {10.0, 0.0, 0.0}, {8.0, 0.0, 0.0}, o);
  EXPECT_FALSE(moving.set);
  EXPECT_NE(moving.reason.find("already moves"), std::string::npos) << moving.reason;
  // A forward axis pointing down (a mis-set rig): no heading from it.
  o.forward_axis_imu = -Eigen::Vector3d::UnitZ();
  EXPECT_FALSE(start_velocity_from_gnss(I, up, {10.0, 0.0, 0.0}, Eigen::Vector3d::Zero(), o).set);
}

}  // namespace
}  // namespace livgo::lidar
