// LIVO-to-ENU alignment: the residual's analytic Jacobian against central differences, the
// gravity tilt, and recovery of yaw, offset and lever arm from a synthetic loop with noise and
// gross outliers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "core/lie.hpp"
#include "estimator/fusion/enu_alignment.hpp"

namespace livgo::fusion {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kTrueEpG(5.0, -3.0, 1.2);
const Eigen::Vector3d kTrueLever(0.1, 0.05, 0.35);
const Eigen::Vector3d kLeverGuess(0.1, 0.1, 0.4);
constexpr double kTrueYaw = 0.7;

Eigen::Matrix3d rot_z(double a) { return so3::exp(Eigen::Vector3d(0, 0, a)); }

// Gravity in G, tilted by 1 degree about a horizontal axis.
Eigen::Vector3d tilted_gravity() {
  return so3::exp(Eigen::Vector3d(1.0, 2.0, 0.0).normalized() * kDeg) *
         Eigen::Vector3d(0, 0, -9.81);
}

// A 40 x 20 m rectangle walked once in `n` samples, heading along the path, with a roll/pitch
// wobble of `wobble_rad`. The wobble is what makes the vertical lever arm observable (it moves
// the antenna horizontally by lever_z * tilt); the other components need the heading changes.
std::vector<AlignmentSample> make_walk(int n, double sigma_h, double sigma_v, double wobble_rad,
                                       unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Matrix3d tilt = tilt_to_enu(tilted_gravity());
  const Eigen::Matrix3d E_R_G = rot_z(kTrueYaw) * tilt;
  const double perimeter = 120.0;
  std::vector<AlignmentSample> samples;
  for (int k = 0; k < n; ++k) {
    const double d = perimeter * k / n;
    Eigen::Vector3d L_p;  // in the levelled frame tilt * G
    double heading;
    if (d < 40.0) {
      L_p << d, 0.0, 0.0;
      heading = 0.0;
    } else if (d < 60.0) {
      L_p << 40.0, d - 40.0, 0.0;
      heading = M_PI / 2;
    } else if (d < 100.0) {
      L_p << 100.0 - d, 20.0, 0.0;
      heading = M_PI;
    } else {
      L_p << 0.0, 120.0 - d, 0.0;
      heading = -M_PI / 2;
    }
    L_p.z() = 0.3 * std::sin(2.0 * M_PI * d / perimeter);
    const double roll = wobble_rad * std::sin(0.9 * d);
    const double pitch = wobble_rad * std::cos(0.55 * d);
    const Eigen::Matrix3d L_R = rot_z(heading) * so3::exp(Eigen::Vector3d(roll, pitch, 0.0));
    AlignmentSample s;
    s.G_R_I = tilt.transpose() * L_R;
    s.G_p_I = tilt.transpose() * L_p;
    s.covariance = Eigen::Vector3d(sigma_h * sigma_h, sigma_h * sigma_h, sigma_v * sigma_v)
                       .asDiagonal();
    s.E_p_r = E_R_G * (s.G_p_I + s.G_R_I * kTrueLever) + kTrueEpG +
              Eigen::Vector3d(sigma_h * noise(rng), sigma_h * noise(rng), sigma_v * noise(rng));
    samples.push_back(s);
  }
  return samples;
}

void expect_pose_recovered(const AlignmentResult& r) {
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_LT(std::abs(r.yaw_rad - kTrueYaw), 0.5 * kDeg);
  EXPECT_LT((r.E_p_G - kTrueEpG).norm(), 0.3);
  const Eigen::Matrix3d expected = rot_z(kTrueYaw) * tilt_to_enu(tilted_gravity());
  EXPECT_LT(so3::log(r.E_R_G.transpose() * expected).norm(), 0.5 * kDeg);
}

// The lever arm is off by default (the rig's guess); these tests exercise its estimation.
AlignmentOptions estimating() {
  AlignmentOptions o;
  o.estimate_lever_arm = true;
  return o;
}

TEST(EnuAlignment, ResidualJacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  auto vec = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(n(rng), n(rng), n(rng)) * s; };
  for (int trial = 0; trial < 20; ++trial) {
    AlignmentSample s;
    s.G_R_I = so3::exp(vec(1.0));
    s.G_p_I = vec(20.0);
    s.E_p_r = vec(20.0);
    const Eigen::Matrix3d tilt = tilt_to_enu(so3::exp(vec(0.2)) * Eigen::Vector3d(0, 0, -9.8));
    Eigen::Matrix<double, 7, 1> x;
    x << 3.0 * n(rng), vec(10.0), vec(0.5);
    auto residual = [&](const Eigen::Matrix<double, 7, 1>& y,
                        Eigen::Matrix<double, 3, 7>* J = nullptr) {
      return alignment_residual(s, tilt, y[0], y.segment<3>(1), y.tail<3>(), J);
    };
    Eigen::Matrix<double, 3, 7> J;
    residual(x, &J);
    const double h = 1e-6;
    for (int c = 0; c < 7; ++c) {
      Eigen::Matrix<double, 7, 1> xp = x, xm = x;
      xp[c] += h;
      xm[c] -= h;
      const Eigen::Vector3d numeric = (residual(xp) - residual(xm)) / (2.0 * h);
      EXPECT_LT((numeric - J.col(c)).norm(), 1e-6 * std::max(1.0, J.col(c).norm()))
          << "trial " << trial << " column " << c;
    }
  }
}

TEST(EnuAlignment, TiltMapsGravityOntoDown) {
  const Eigen::Vector3d g =
      so3::exp(Eigen::Vector3d(0.3, -1.0, 0.0).normalized() * 2.0 * kDeg) *
      Eigen::Vector3d(0, 0, -9.81);
  const Eigen::Matrix3d tilt = tilt_to_enu(g);
  EXPECT_LT((tilt * g - Eigen::Vector3d(0, 0, -9.81)).norm(), 1e-12);
  EXPECT_LT((tilt.transpose() * tilt - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(tilt.determinant(), 1.0, 1e-12);
  // Shortest arc: 2 degrees about a horizontal axis, no yaw of its own.
  const Eigen::Vector3d phi = so3::log(tilt);
  EXPECT_NEAR(phi.norm(), 2.0 * kDeg, 1e-12);
  EXPECT_NEAR(phi.z(), 0.0, 1e-12);

  EXPECT_LT((tilt_to_enu(Eigen::Vector3d(0, 0, -9.8)) - Eigen::Matrix3d::Identity()).norm(),
            1e-15);
  const Eigen::Vector3d up(0, 0, 9.8);
  EXPECT_LT((tilt_to_enu(up) * up - Eigen::Vector3d(0, 0, -9.8)).norm(), 1e-12);
}

TEST(EnuAlignment, RecoversYawAndOffsetFromNoisyLoop) {
  // With 1 m GNSS noise the lever arm stays close to its prior, and the bounds have ~2 sigma
  // of margin: on a loop driven one way the along-track lever mimics a yaw about the centre,
  // and the vertical lever mimics E_p_G.z. A large wobble would half-observe the vertical
  // lever and move E_p_G.z with its noise, so it is kept small here.
  const auto samples = make_walk(300, 1.0, 2.0, 0.02, 42);
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, estimating());
  expect_pose_recovered(r);
  EXPECT_EQ(r.samples, 300 - r.outliers);
  EXPECT_LE(r.outliers, 3);
  EXPECT_GT(r.rms_m, 1.0);
  EXPECT_LT(r.rms_m, 3.5);
  // The reported uncertainty is consistent with the error.
  EXPECT_LT(std::abs(r.yaw_rad - kTrueYaw), 4.0 * std::sqrt(r.covariance(0, 0)));
  EXPECT_GT(r.covariance(4, 4), 0.0);
}

TEST(EnuAlignment, RecoversLeverArmWithPreciseGnss) {
  const auto samples = make_walk(300, 0.01, 0.02, 0.15, 3);
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, estimating());
  expect_pose_recovered(r);
  EXPECT_LE(r.outliers, 3);  // a good sample exceeds the 4-sigma test with p ~ 0.1%
  EXPECT_LT((r.lever_arm - kTrueLever).norm(), 0.01) << r.lever_arm.transpose();
  EXPECT_LT(std::abs(r.yaw_rad - kTrueYaw), 0.02 * kDeg);
  EXPECT_LT((r.E_p_G - kTrueEpG).norm(), 0.01);
}

TEST(EnuAlignment, FixedLeverArmIsKeptWithZeroCovariance) {
  const auto samples = make_walk(300, 0.01, 0.02, 0.15, 5);
  AlignmentOptions options;
  options.estimate_lever_arm = false;
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kTrueLever, options);
  expect_pose_recovered(r);
  EXPECT_TRUE(r.lever_arm == kTrueLever) << r.lever_arm.transpose();
  EXPECT_TRUE(r.covariance.rightCols<3>().isZero(0.0));
  EXPECT_TRUE(r.covariance.bottomRows<3>().isZero(0.0));
  EXPECT_GT(r.covariance(0, 0), 0.0);
}

TEST(EnuAlignment, DropsGrossOutliers) {
  auto samples = make_walk(300, 1.0, 2.0, 0.02, 42);
  const Eigen::Vector3d jumps[] = {{50, 0, 0}, {0, -50, 0}, {35, 35, 0}, {0, 0, 50}, {-50, 0, 5}};
  for (int j = 0; j < 5; ++j) samples[static_cast<size_t>(17 + 59 * j)].E_p_r += jumps[j];
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, estimating());
  expect_pose_recovered(r);
  EXPECT_GE(r.outliers, 5);
  EXPECT_LE(r.outliers, 8);
  EXPECT_EQ(r.samples + r.outliers, 300);
  EXPECT_LT(r.rms_m, 3.5);
}

TEST(EnuAlignment, RejectsTooFewSamples) {
  const auto samples = make_walk(20, 1.0, 2.0, 0.02, 1);
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, estimating());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("20"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("50"), std::string::npos) << r.reason;
}

TEST(EnuAlignment, RejectsShortStraightPath) {
  // 100 samples along 8 m of the first side: plenty of samples, too little extent for yaw.
  auto samples = make_walk(1500, 1.0, 2.0, 0.02, 1);
  samples.resize(100);
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, estimating());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("min_path_m"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("15.00"), std::string::npos) << r.reason;
}

// A 1.2 km x 0.4 km circuit (the UAV's kind) whose G is 4 mrad off the level the filter's
// gravity says: the yaw fit alone leaves that tilt (metres of height at the far end); the tilt
// correction finds it from the positions. On a 40 m walk the prior keeps it near zero.
std::vector<AlignmentSample> make_circuit(double length, double width, int n,
                                          const Eigen::Matrix3d& E_R_G, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<AlignmentSample> samples;
  const double perimeter = 2.0 * (length + width);
  for (int k = 0; k < n; ++k) {
    const double d = perimeter * k / n;
    Eigen::Vector3d p;
    if (d < length) p << d, 0, 0;
    else if (d < length + width) p << length, d - length, 0;
    else if (d < 2 * length + width) p << 2 * length + width - d, width, 0;
    else p << 0, perimeter - d, 0;
    AlignmentSample s;
    s.G_R_I = Eigen::Matrix3d::Identity();
    s.G_p_I = p;
    s.covariance = Eigen::Vector3d(0.25, 0.25, 1.0).asDiagonal();
    s.E_p_r = E_R_G * (s.G_p_I + kLeverGuess) + kTrueEpG +
              Eigen::Vector3d(0.5 * noise(rng), 0.5 * noise(rng), 1.0 * noise(rng));
    samples.push_back(s);
  }
  return samples;
}

TEST(EnuAlignment, TiltCorrectionFindsTheMapsLevelOverALongCircuit) {
  const Eigen::Vector3d gravity(0, 0, -9.81);  // what the filter believes in G
  const Eigen::Vector2d true_tilt(-0.0025, 0.004);
  const Eigen::Matrix3d E_R_G =
      so3::exp(Eigen::Vector3d(true_tilt.x(), true_tilt.y(), 0.0)) * rot_z(kTrueYaw);
  const auto samples = make_circuit(1200.0, 400.0, 600, E_R_G, 7);
  AlignmentOptions o;
  const AlignmentResult plain = align_to_enu(samples, gravity, kLeverGuess, o);
  ASSERT_TRUE(plain.ok) << plain.reason;
  EXPECT_GT(so3::log(plain.E_R_G.transpose() * E_R_G).norm(), 0.004);
  EXPECT_EQ(plain.tilt_correction_rad, Eigen::Vector2d::Zero());
  o.tilt_sigma_rad = 0.01;
  const AlignmentResult r = align_to_enu(samples, gravity, kLeverGuess, o);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_LT(so3::log(r.E_R_G.transpose() * E_R_G).norm(), 3e-4);
  EXPECT_LT((r.tilt_correction_rad - true_tilt).norm(), 3e-4);
  EXPECT_LT((r.E_p_G - kTrueEpG).norm(), 0.2);
  // Honest sigma: the error within four of them, and they are small over 1.2 km.
  EXPECT_LT((r.tilt_correction_rad - true_tilt).cwiseAbs().maxCoeff(),
            4.0 * r.tilt_correction_sigma_rad.maxCoeff() + 1e-5);
  EXPECT_LT(r.tilt_correction_sigma_rad.maxCoeff(), 2e-4);
  EXPECT_LT(r.rms_m, plain.rms_m);
  // The same correction for another gravity estimate: rotation_for_gravity composes it.
  EXPECT_LT(so3::log(r.rotation_for_gravity(gravity).transpose() * r.E_R_G).norm(), 1e-12);
}

TEST(EnuAlignment, TiltCorrectionStaysWithTheGravityOnAShortWalk) {
  const auto samples = make_walk(300, 1.0, 2.0, 0.02, 42);
  AlignmentOptions o;
  o.tilt_sigma_rad = 0.005;
  const AlignmentResult r = align_to_enu(samples, tilted_gravity(), kLeverGuess, o);
  expect_pose_recovered(r);
  // 40 m of path with metre noise says little about a tilt: the prior's sigma stays.
  EXPECT_GT(r.tilt_correction_sigma_rad.minCoeff(), 0.5 * o.tilt_sigma_rad);
  EXPECT_LT(r.tilt_correction_rad.norm(), 2.0 * o.tilt_sigma_rad);
}

TEST(EnuAlignment, OptionsBindYaml) {
  const Config config = Config::from_string(
      "gnss_alignment:\n  min_samples: 10\n  estimate_lever_arm: true\n  outlier_sigmas: 5\n",
      "test.yaml");
  const auto o = config.get<AlignmentOptions>("gnss_alignment");
  EXPECT_EQ(o.min_samples, 10);
  EXPECT_TRUE(o.estimate_lever_arm);
  EXPECT_EQ(o.outlier_sigmas, 5.0);
  EXPECT_EQ(o.min_path_m, AlignmentOptions{}.min_path_m);
}

// Right after the georeference: the state's position is moved toward the newest GNSS-only
// fix by the Kalman weight of the alignment's misfit against the fix's covariance, and loses
// the odometry's correlations (velocity and attitude stay where they were).
TEST(ConditionOnFix, MovesThePositionByTheKalmanWeightAndDecorrelatesIt) {
  namespace idx = esikf::idx;
  AlignmentResult a;
  a.E_R_G = rot_z(0.3);
  a.E_p_G = Eigen::Vector3d(1.0, 2.0, 3.0);
  a.lever_arm = kLeverGuess;
  a.rms_m = 0.5;
  AlignmentSample fix;
  fix.G_R_I = rot_z(0.1);
  fix.G_p_I = Eigen::Vector3d(10.0, 5.0, 0.2);
  const Eigen::Vector3d predicted = a.E_R_G * (fix.G_p_I + fix.G_R_I * a.lever_arm) + a.E_p_G;
  const Eigen::Vector3d misfit(0.6, -0.3, 0.2);
  fix.E_p_r = predicted + misfit;
  fix.covariance = Eigen::Matrix3d::Identity() * 0.25 * 0.25;

  esikf::State x;
  x.p = fix.G_p_I + Eigen::Vector3d(0.04, -0.02, 0.0);  // the state is a few ms later
  x.v = Eigen::Vector3d(1.5, 0.2, 0.0);
  // Dead-reckoning covariance: metres of position, strongly correlated with the velocity.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, idx::dim, idx::dim> A;
  for (int i = 0; i < A.size(); ++i) A.data()[i] = 0.1 * n(rng);
  esikf::Covariance P = A * A.transpose() + esikf::Covariance::Identity() * 1e-3;
  P.block<3, 3>(idx::pos, idx::pos) += Eigen::Matrix3d::Identity() * 4.0;
  P.block<3, 3>(idx::pos, idx::vel) += Eigen::Matrix3d::Identity() * 0.8;
  P.block<3, 3>(idx::vel, idx::pos) += Eigen::Matrix3d::Identity() * 0.8;
  const esikf::Covariance P_before = P;
  const esikf::State before = x;

  condition_on_fix(a, fix, x, P);

  // Weight rms^2 / (rms^2 + sigma^2) = 0.25 / 0.3125 = 0.8 on every axis, in ENU.
  const Eigen::Vector3d moved_enu = a.E_R_G * (x.p - before.p);
  EXPECT_LT((moved_enu - 0.8 * misfit).norm(), 1e-9) << moved_enu.transpose();
  EXPECT_LT((x.v - before.v).norm(), 1e-12);
  EXPECT_LT((x.R - before.R).norm(), 1e-12);
  EXPECT_LT((x.accel_bias - before.accel_bias).norm(), 1e-12);
  // Posterior: 0.25 * 0.0625 / 0.3125 = 0.05 m^2 per axis, no cross terms.
  EXPECT_LT((P.block<3, 3>(idx::pos, idx::pos) - Eigen::Matrix3d::Identity() * 0.05).norm(), 1e-9);
  for (int j = 0; j < idx::dim; ++j) {
    if (j >= idx::pos && j < idx::pos + 3) continue;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(P(idx::pos + i, j), 0.0);
      EXPECT_EQ(P(j, idx::pos + i), 0.0);
    }
  }
  // The rest of the covariance is untouched.
  EXPECT_LT((P.block<3, 3>(idx::vel, idx::vel) - P_before.block<3, 3>(idx::vel, idx::vel)).norm(), 1e-12);
  EXPECT_TRUE((P - P.transpose()).norm() < 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<esikf::Covariance>(P).eigenvalues().minCoeff(), 0.0);
}

// With the map offset a state the fix moves the map with the position: p - m, what the
// LiDAR sees, is left where it was, and its covariance is not widened.
TEST(ConditionOnFix, WithMapOffsetMovesTheMapAlong) {
  namespace idx = esikf::idx;
  AlignmentResult a;
  a.E_R_G = rot_z(0.3);
  a.lever_arm = kLeverGuess;
  a.rms_m = 0.5;
  AlignmentSample fix;
  fix.G_p_I = Eigen::Vector3d(10.0, 5.0, 0.2);
  const Eigen::Vector3d misfit(0.6, -0.3, 0.2);
  fix.E_p_r = a.E_R_G * (fix.G_p_I + fix.G_R_I * a.lever_arm) + a.E_p_G + misfit;
  fix.covariance = Eigen::Matrix3d::Identity() * 0.25 * 0.25;
  esikf::State x;
  x.p = fix.G_p_I;
  esikf::Covariance P = esikf::Covariance::Identity() * 0.01;
  condition_on_fix(a, fix, x, P, true);
  EXPECT_LT((a.E_R_G * x.p - a.E_R_G * fix.G_p_I - 0.8 * misfit).norm(), 1e-9);
  EXPECT_LT((x.map_offset - (x.p - fix.G_p_I)).norm(), 1e-12);
  EXPECT_LT(esikf::map_relative_position_covariance(P, true).norm(), 1e-12);
  EXPECT_LT((P.block<3, 3>(idx::map_offset, idx::map_offset) -
             Eigen::Matrix3d::Identity() * 0.05).norm(), 1e-9);
  EXPECT_EQ(P(idx::map_offset, idx::vel), 0.0);
  EXPECT_TRUE((P - P.transpose()).norm() < 1e-12);
}

// A fix metres beyond what the alignment's misfit and its own covariance allow is not used.
TEST(ConditionOnFix, ImplausibleFixIsNotUsed) {
  namespace idx = esikf::idx;
  AlignmentResult a;
  a.rms_m = 0.2;
  AlignmentSample fix;
  fix.E_p_r = Eigen::Vector3d(8.0, 0.0, 0.0);  // 8 m against sigma 0.3 m
  fix.covariance = Eigen::Matrix3d::Identity() * 0.05;
  esikf::State x;
  esikf::Covariance P = esikf::Covariance::Identity();
  const Eigen::Vector3d moved = condition_on_fix(a, fix, x, P);
  EXPECT_EQ(moved.norm(), 0.0);
  EXPECT_EQ(x.p.norm(), 0.0);
  EXPECT_NEAR(P(idx::pos, idx::pos), 0.04, 1e-12);  // the misfit's variance all the same
  EXPECT_EQ(P(idx::pos, idx::vel), 0.0);
}

// A perfect alignment (no misfit) with a sharp fix leaves the position where it was.
TEST(ConditionOnFix, NoMisfitNoMove) {
  namespace idx = esikf::idx;
  AlignmentResult a;
  a.E_R_G = rot_z(-1.0);
  a.rms_m = 0.05;
  AlignmentSample fix;
  fix.G_p_I = Eigen::Vector3d(3.0, 4.0, 0.0);
  fix.E_p_r = a.E_R_G * fix.G_p_I + a.E_p_G;
  fix.covariance = Eigen::Matrix3d::Identity() * 0.01;
  esikf::State x;
  x.p = fix.G_p_I;
  esikf::Covariance P = esikf::Covariance::Identity();
  condition_on_fix(a, fix, x, P);
  EXPECT_LT((x.p - fix.G_p_I).norm(), 1e-12);
  EXPECT_LT(P(idx::pos, idx::pos), 0.05 * 0.05);
}

}  // namespace
}  // namespace livgo::fusion
