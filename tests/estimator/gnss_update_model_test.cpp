// The ESIKF's GNSS measurement model (estimator/fusion/gnss_update_model.hpp): the antenna of
// a body state mapped to ECEF against an independent path through the ENU frame, every row
// type's Jacobian over gnss_columns() against central differences of its residual on random
// states (boxplus perturbations, so the rotation is the right perturbation R Exp(d)), the
// stacking of the rows by GnssUpdateModel::linearize, and the empty model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/geodesy/enu_frame.hpp"
#include "core/lie.hpp"
#include "estimator/esikf/state.hpp"
#include "estimator/fusion/enu_alignment.hpp"
#include "estimator/fusion/gnss_update_model.hpp"
#include "estimator/gnss/measurement_models.hpp"
#include "estimator/gnss/satellite_geometry.hpp"

namespace livgo::fusion {
namespace {

namespace idx = esikf::idx;
using esikf::ErrorVector;
using esikf::State;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr int kTrials = 20;

// The local frame G: yawed against ENU and offset from the ENU origin (near Shanghai).
const geo::Geodetic kOrigin{31.0, 121.0, 15.0};
constexpr double kYaw = 0.7;
const Eigen::Vector3d kEpG(5.0, -3.0, 1.2);
const Eigen::Vector3d kLeverArm(0.1, 0.05, 0.35);
const Eigen::Vector3d kGyro(0.1, -0.2, 0.3);

// The geometry and two satellites about 20 000 km away, high in the sky, moving ~3 km/s.
struct Scene {
  geo::EnuFrame enu{kOrigin};
  Eigen::Matrix3d E_R_G = so3::exp(Eigen::Vector3d(0.0, 0.0, kYaw));
  AntennaGeometry geometry;
  Eigen::Vector3d satellite, satellite_velocity;    // ECEF
  Eigen::Vector3d satellite2, satellite2_velocity;  // ECEF

  Scene() {
    geometry.G_to_ecef = gnss::local_to_ecef(E_R_G, kEpG, enu);
    geometry.lever_arm = kLeverArm;
    geometry.gyro = kGyro;
    satellite = enu.to_ecef(Eigen::Vector3d(7.0e6, -4.0e6, 1.8e7));
    satellite_velocity = enu.rotation_from_ecef().transpose() * Eigen::Vector3d(-1500, 2600, 300);
    satellite2 = enu.to_ecef(Eigen::Vector3d(-9.0e6, 6.0e6, 1.6e7));
    satellite2_velocity = enu.rotation_from_ecef().transpose() * Eigen::Vector3d(2200, 1700, -900);
  }
};

// The antenna of x by a path that shares no code with antenna_in_ecef: into ENU by the
// alignment, into ECEF by the ENU frame; omega is the measured rate minus the gyro bias.
struct Antenna {
  Eigen::Vector3d position, velocity;  // ECEF
};
Antenna independent_antenna(const Scene& s, const State& x) {
  const Eigen::Vector3d omega = kGyro - x.gyro_bias;
  const Eigen::Vector3d p_G = x.p + x.R * kLeverArm;
  const Eigen::Vector3d v_G = x.v + x.R * omega.cross(kLeverArm);
  const Eigen::Vector3d v_enu = s.E_R_G * v_G;
  return Antenna{s.enu.to_ecef(s.E_R_G * p_G + kEpG),
                 s.enu.rotation_from_ecef().transpose() * v_enu};
}

class Draw {
 public:
  explicit Draw(unsigned seed) : rng_(seed) {}
  double normal(double sigma) { return sigma * normal_(rng_); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform_(rng_); }
  Eigen::Vector3d normal3(double sigma) {
    const double a = normal(sigma), b = normal(sigma), c = normal(sigma);
    return Eigen::Vector3d(a, b, c);
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// Rotation anywhere, position within ~100 m of the origin of G, walking speed, a small gyro
// bias, clocks of tens of metres and a drift.
State random_state(Draw& d) {
  State x;
  x.R = so3::exp(d.normal3(1.0));
  const double east = d.uniform(-60.0, 60.0), north = d.uniform(-60.0, 60.0);
  x.p = Eigen::Vector3d(east, north, d.uniform(-5.0, 5.0));
  Eigen::Vector3d direction = d.normal3(1.0);
  direction.normalize();
  x.v = direction * d.uniform(1.0, 2.0);
  x.gyro_bias = d.normal3(0.01);
  x.accel_bias = d.normal3(0.05);
  for (int k = 0; k < kNumClockSystems; ++k) x.clock_bias_m[k] = d.uniform(-50.0, 50.0);
  x.clock_drift_mps = d.uniform(-1.0, 1.0);
  return x;
}

// ---- rows, each with a small innovation at x ----

GnssRow pseudorange_row(const Scene& s, const State& x, const Eigen::Vector3d& satellite,
                        SatelliteId sat) {
  gnss::CodeMeasurement code;
  code.sat = sat;
  code.frequency_hz = 1575.42e6;
  code.iono_scale = 1.0;
  code.code_bias_m = -1.4;
  gnss::SatelliteAtTransmission transmission;
  transmission.state.sat = sat;
  transmission.state.position_ecef = satellite;
  transmission.state.clock_bias_s = 1.5e-5;
  gnss::AtmosphereDelays atmosphere;
  atmosphere.troposphere_m = 3.1;
  atmosphere.ionosphere_l1_m = 6.2;
  const std::optional<gnss::PseudorangeTerm> term =
      gnss::make_pseudorange_term(code, transmission, atmosphere, 0.5);
  EXPECT_TRUE(term.has_value());
  GnssRow row;
  row.type = RowType::pseudorange;
  row.sat = sat;
  row.pseudorange = term.value();
  row.pseudorange.measured_m =
      gnss::predict_pseudorange(row.pseudorange, independent_antenna(s, x).position,
                                x.clock_bias_m) +
      2.5;
  return row;
}

GnssRow pseudorange_row(const Scene& s, const State& x) {
  // Galileo: the clock column is not the first one.
  return pseudorange_row(s, x, s.satellite, SatelliteId{GnssSystem::galileo, 11});
}

GnssRow doppler_row(const Scene& s, const State& x) {
  GnssRow row;
  row.type = RowType::doppler;
  row.sat = SatelliteId{GnssSystem::gps, 5};
  gnss::DopplerTerm& t = row.doppler;
  t.sat = row.sat;
  t.satellite_ecef = s.satellite;
  t.satellite_velocity_ecef = s.satellite_velocity;
  t.satellite_clock_drift_mps = 0.003;
  t.variance_m2s2 = 0.01;
  const Antenna a = independent_antenna(s, x);
  t.measured_range_rate_mps =
      gnss::predict_range_rate(t, a.position, a.velocity, x.clock_drift_mps) - 0.05;
  return row;
}

// The previous epoch, about a second earlier.
gnss::TdcpAnchor tdcp_anchor(const Scene& s, const State& x) {
  gnss::TdcpAnchor anchor;
  anchor.antenna_ecef = independent_antenna(s, x).position - Eigen::Vector3d(0.8, -1.1, 0.3);
  anchor.clock_bias_m = x.clock_bias_m - gnss::ClockBiases(0.3, 0.2, 0.1, 0.4);
  return anchor;
}

GnssRow tdcp_row(const Scene& s, const State& x, const gnss::TdcpAnchor& anchor) {
  GnssRow row;
  row.type = RowType::tdcp;
  row.sat = SatelliteId{GnssSystem::beidou, 23};
  gnss::TdcpTerm& t = row.tdcp;
  t.sat = row.sat;
  t.clock = ClockSystem::beidou;
  t.anchor_satellite_ecef = s.satellite2 - s.satellite2_velocity;
  t.satellite_ecef = s.satellite2;
  t.anchor_satellite_clock_m = 100.0;
  t.satellite_clock_m = 100.02;
  t.variance_m2 = 2e-5;
  t.phase_difference_m =
      gnss::predict_tdcp(t, anchor, independent_antenna(s, x).position, x.clock_bias_m) + 0.02;
  return row;
}

double measured(const GnssRow& row) {
  switch (row.type) {
    case RowType::pseudorange: return row.pseudorange.measured_m;
    case RowType::doppler: return row.doppler.measured_range_rate_mps;
    case RowType::tdcp: return row.tdcp.phase_difference_m;
  }
  return 0.0;
}

// ---- central differences over gnss_columns() ----

enum class Block { rotation, position, velocity, gyro_bias, clock, drift, gravity, other };

Block block_of(int column) {
  if (column >= idx::rot && column < idx::rot + 3) return Block::rotation;
  if (column >= idx::pos && column < idx::pos + 3) return Block::position;
  if (column >= idx::vel && column < idx::vel + 3) return Block::velocity;
  if (column >= idx::gyro_bias && column < idx::gyro_bias + 3) return Block::gyro_bias;
  if (column >= idx::clock && column < idx::clock + kNumClockSystems) return Block::clock;
  if (column == idx::drift) return Block::drift;
  if (column >= idx::gravity && column < idx::gravity + 2) return Block::gravity;
  return Block::other;
}

// Steps that balance round-off against truncation. The ranges are ~2e7 m, so one evaluation
// of a pseudorange or TDCP row carries ~1e-8 m of round-off: the rotation (which moves the
// antenna by 0.37 m per rad) needs a step of a few mrad, the position a step of metres (the
// range's curvature is 1/rho ~ 5e-8 per m). The Doppler rows are ~1e3 m/s (round-off ~1e-12).
double step_of(Block block, RowType type) {
  switch (block) {
    case Block::rotation: return type == RowType::doppler ? 1e-4 : 5e-3;
    case Block::position: return 1.0;
    case Block::velocity: return 1e-3;
    case Block::gyro_bias: return 1e-4;
    case Block::clock: return 1.0;
    case Block::drift: return 1e-3;
    case Block::gravity: return 1e-4;
    case Block::other: break;
  }
  return 1e-4;
}

// Bound on the central difference's error: round-off of two evaluations of size `magnitude`
// (a few ulp each) over the step 2h, plus the truncation h^2/6 |h'''| with |h'''| at most
// `curvature` (taken three times).
double difference_tolerance(double magnitude, double step, double curvature) {
  return 1e-9 + 8.0 * kEps * magnitude / step + 0.5 * curvature * step * step;
}

struct NumericRow {
  Eigen::RowVectorXd jacobian;   // over gnss_columns()
  Eigen::RowVectorXd tolerance;  // difference_tolerance of each column
};

// d h(x (+) d) / d d by central differences over gnss_columns(), with h = z - residual, so
// dh = -dr (differencing the residuals directly avoids the round-off of z - r). With
// `hold_position` the row sees the antenna position of x itself: the Doppler model's own
// approximation (its line of sight does not move with the state).
NumericRow numeric_row(const GnssRow& row, const State& x, const AntennaGeometry& geometry,
                       const gnss::TdcpAnchor& anchor, bool hold_position) {
  const std::vector<int>& columns = gnss_columns();
  const gnss::AntennaKinematics at_x = antenna_in_ecef(x, geometry);
  auto residual = [&](const ErrorVector& d) {
    const State y = esikf::boxplus(x, d);
    gnss::AntennaKinematics antenna = antenna_in_ecef(y, geometry);
    if (hold_position) antenna.position = at_x.position;
    return linearize_row(row, y, antenna, anchor).residual;
  };
  // Size of what one evaluation rounds: the range (and the pseudorange itself), or the
  // satellite's velocity for the range rate.
  double magnitude = 0.0;
  switch (row.type) {
    case RowType::pseudorange:
      magnitude = std::max(std::abs(measured(row)),
                           (row.pseudorange.satellite_ecef - at_x.position).norm());
      break;
    case RowType::tdcp:
      magnitude = (row.tdcp.satellite_ecef - at_x.position).norm();
      break;
    case RowType::doppler:
      magnitude = std::abs(measured(row)) + row.doppler.satellite_velocity_ecef.norm() +
                  at_x.velocity.norm();
      break;
  }
  // |h'''| along a rotation: |t| for the position, |omega x t| <= |omega| |t| for the velocity.
  const double omega = (geometry.gyro - x.gyro_bias).norm();
  const double rotation_curvature = geometry.lever_arm.norm() * (1.0 + omega);
  NumericRow out;
  out.jacobian.resize(static_cast<Eigen::Index>(columns.size()));
  out.tolerance.resize(static_cast<Eigen::Index>(columns.size()));
  for (size_t k = 0; k < columns.size(); ++k) {
    const Block block = block_of(columns[k]);
    const double h = step_of(block, row.type);
    ErrorVector d = ErrorVector::Zero();
    d[columns[k]] = h;
    const double plus = residual(d);
    d[columns[k]] = -h;
    const double minus = residual(d);
    const Eigen::Index i = static_cast<Eigen::Index>(k);
    out.jacobian[i] = -(plus - minus) / (2.0 * h);
    out.tolerance[i] = difference_tolerance(
        magnitude, h, block == Block::rotation ? rotation_curvature : 1e-12);
  }
  return out;
}

// ---- tests ----

TEST(GnssUpdateModel, ColumnsAreRotationPositionVelocityGyroBiasClocksDriftGravity) {
  std::vector<int> expected;
  for (int i = 0; i < 3; ++i) expected.push_back(idx::rot + i);
  for (int i = 0; i < 3; ++i) expected.push_back(idx::pos + i);
  for (int i = 0; i < 3; ++i) expected.push_back(idx::vel + i);
  for (int i = 0; i < 3; ++i) expected.push_back(idx::gyro_bias + i);
  for (int i = 0; i < kNumClockSystems; ++i) expected.push_back(idx::clock + i);
  expected.push_back(idx::drift);
  for (int i = 0; i < 2; ++i) expected.push_back(idx::gravity + i);
  EXPECT_EQ(gnss_columns(), expected);
}

TEST(GnssUpdateModel, AntennaInEcefIsTheLeverArmThroughTheAlignment) {
  const Scene s;
  Draw draw(11);
  for (int trial = 0; trial < kTrials; ++trial) {
    const State x = random_state(draw);
    const gnss::AntennaKinematics a = antenna_in_ecef(x, s.geometry);
    const Antenna expected = independent_antenna(s, x);
    // ECEF coordinates are ~6e6 m: a few ulp of them.
    EXPECT_LT((a.position - expected.position).norm(), 1e-6) << "trial " << trial;
    EXPECT_LT((a.velocity - expected.velocity).norm(), 1e-12) << "trial " << trial;
    // Near the surface, 31 deg N 121 deg E.
    EXPECT_NEAR(a.position.norm(), 6.372e6, 1.5e4);
  }
  // The gyro bias is subtracted from the measured rate: a bias equal to the rate leaves the
  // antenna with the body's velocity.
  State x;
  x.R = so3::exp(Eigen::Vector3d(0.2, -0.1, 1.0));
  x.v = Eigen::Vector3d(1.0, -0.5, 0.2);
  x.gyro_bias = kGyro;
  const Eigen::Vector3d body_velocity_ecef =
      s.enu.rotation_from_ecef().transpose() * (s.E_R_G * x.v);
  EXPECT_LT((antenna_in_ecef(x, s.geometry).velocity - body_velocity_ecef).norm(), 1e-12);
}

// Pseudorange and TDCP: rotation and position through p_ant = p + R t into ECEF, the clock of
// the term's system; no velocity, gyro-bias or drift dependence at all.
void check_position_row(const GnssRow& row, const State& x, const AntennaGeometry& geometry,
                        const gnss::TdcpAnchor& anchor, int clock_column, int trial) {
  const std::vector<int>& columns = gnss_columns();
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry);
  const RowLinearization lin = linearize_row(row, x, antenna, anchor);
  ASSERT_EQ(lin.jacobian.cols(), static_cast<Eigen::Index>(columns.size()));
  const NumericRow numeric = numeric_row(row, x, geometry, anchor, false);
  for (size_t k = 0; k < columns.size(); ++k) {
    const Eigen::Index i = static_cast<Eigen::Index>(k);
    const Block block = block_of(columns[k]);
    // A map that does not follow the gravity: no gravity columns either.
    const bool independent = block == Block::velocity || block == Block::gyro_bias ||
                             block == Block::drift || block == Block::gravity ||
                             (block == Block::clock && columns[k] != clock_column);
    if (independent) {
      EXPECT_EQ(lin.jacobian[i], 0.0) << "column " << columns[k] << " trial " << trial;
      EXPECT_EQ(numeric.jacobian[i], 0.0) << "column " << columns[k] << " trial " << trial;
    } else {
      EXPECT_NEAR(lin.jacobian[i], numeric.jacobian[i], numeric.tolerance[i])
          << "column " << columns[k] << " trial " << trial;
    }
  }
  // The term's clock enters with +1; the position block is the range gradient: a unit row
  // up to its Sagnac part (OMGE/c) |(-y_s, x_s)|, below 1e-5.
  EXPECT_EQ(lin.jacobian[12 + (clock_column - idx::clock)], 1.0);
  EXPECT_NEAR(lin.jacobian.segment<3>(3).norm(), 1.0, 2e-5);
  // The rotation block is at most the lever arm long.
  EXPECT_LE(lin.jacobian.segment<3>(0).norm(), kLeverArm.norm() * (1.0 + 2e-5));
}

TEST(GnssUpdateModel, PseudorangeRowMatchesCentralDifferences) {
  const Scene s;
  Draw draw(1);
  for (int trial = 0; trial < kTrials; ++trial) {
    const State x = random_state(draw);
    const GnssRow row = pseudorange_row(s, x);
    const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);  // unused by the row
    const RowLinearization lin = linearize_row(row, x, antenna_in_ecef(x, s.geometry), anchor);
    // The innovation put into the measurement at the independent antenna position.
    EXPECT_NEAR(lin.residual, 2.5, 1e-6) << "trial " << trial;
    EXPECT_EQ(lin.variance, 0.5);
    check_position_row(row, x, s.geometry, anchor, idx::clock + 2 /* galileo */, trial);
  }
}

TEST(GnssUpdateModel, TdcpRowMatchesCentralDifferences) {
  const Scene s;
  Draw draw(2);
  for (int trial = 0; trial < kTrials; ++trial) {
    const State x = random_state(draw);
    const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);
    const GnssRow row = tdcp_row(s, x, anchor);
    const RowLinearization lin = linearize_row(row, x, antenna_in_ecef(x, s.geometry), anchor);
    EXPECT_NEAR(lin.residual, 0.02, 1e-6) << "trial " << trial;
    EXPECT_EQ(lin.variance, 2e-5);
    check_position_row(row, x, s.geometry, anchor, idx::clock + 1 /* beidou */, trial);
  }
}

TEST(GnssUpdateModel, DopplerRowMatchesCentralDifferences) {
  const Scene s;
  Draw draw(3);
  const std::vector<int>& columns = gnss_columns();
  for (int trial = 0; trial < kTrials; ++trial) {
    const State x = random_state(draw);
    const GnssRow row = doppler_row(s, x);
    const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);  // unused by the row
    const gnss::AntennaKinematics antenna = antenna_in_ecef(x, s.geometry);
    const RowLinearization lin = linearize_row(row, x, antenna, anchor);
    ASSERT_EQ(lin.jacobian.cols(), static_cast<Eigen::Index>(columns.size()));
    EXPECT_NEAR(lin.residual, -0.05, 1e-9) << "trial " << trial;
    EXPECT_EQ(lin.variance, 0.01);

    // The model's Jacobian is exact for the model's approximation: the line of sight held at
    // the linearisation point. Rotation (through omega x t), velocity, gyro bias (through
    // omega = gyro - b_g) and drift; no position and no clock bias columns.
    const NumericRow held = numeric_row(row, x, s.geometry, anchor, true);
    for (size_t k = 0; k < columns.size(); ++k) {
      const Eigen::Index i = static_cast<Eigen::Index>(k);
      const Block block = block_of(columns[k]);
      if (block == Block::position || block == Block::clock) {
        EXPECT_EQ(lin.jacobian[i], 0.0) << "column " << columns[k] << " trial " << trial;
        if (block == Block::clock) {
          EXPECT_EQ(held.jacobian[i], 0.0) << "column " << columns[k] << " trial " << trial;
        }
      } else {
        EXPECT_NEAR(lin.jacobian[i], held.jacobian[i], held.tolerance[i])
            << "column " << columns[k] << " trial " << trial;
      }
    }
    EXPECT_EQ(lin.jacobian[16], 1.0);  // c dt_r_dot
    EXPECT_NEAR(lin.jacobian.segment<3>(6).norm(), 1.0, 2e-5);

    // What the approximation leaves out: the line of sight moves with the antenna position,
    // d(u . (v_s - v)) / dp = -(v_s - v)^T (I - u u^T) / rho (plus a Sagnac part below 1e-9),
    // ~1.5e-4 (m/s)/m here. Without holding the position, the numeric position columns are
    // that, and the rotation columns differ from the model's by that times d p / d theta.
    const NumericRow full = numeric_row(row, x, s.geometry, anchor, false);
    const Eigen::Vector3d los = row.doppler.satellite_ecef - antenna.position;
    const double rho = los.norm();
    const Eigen::Vector3d u = los / rho;
    const Eigen::RowVector3d d_los =
        -(row.doppler.satellite_velocity_ecef - antenna.velocity).transpose() *
        (Eigen::Matrix3d::Identity() - u * u.transpose()) / rho;
    EXPECT_LT(d_los.norm(), 2e-4);
    const Eigen::RowVector3d neglected_position = d_los * antenna.dposition_dposition;
    const Eigen::RowVector3d neglected_rotation = d_los * antenna.dposition_drotation;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(full.jacobian[3 + j], neglected_position[j], full.tolerance[3 + j] + 1e-8)
          << "position column " << j << " trial " << trial;
      EXPECT_NEAR(full.jacobian[j], lin.jacobian[j] + neglected_rotation[j],
                  full.tolerance[j] + 1e-8)
          << "rotation column " << j << " trial " << trial;
    }
    for (Eigen::Index i = 6; i < full.jacobian.size(); ++i) {
      EXPECT_EQ(full.jacobian[i], held.jacobian[i]) << "column " << columns[static_cast<size_t>(i)];
    }
  }
}

TEST(GnssUpdateModel, LinearizeStacksTheRowsInOrder) {
  const Scene s;
  Draw draw(4);
  const State x = random_state(draw);
  const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);
  std::vector<GnssRow> rows;
  rows.push_back(pseudorange_row(s, x));
  rows.back().variance_scale = 4.0;
  rows.push_back(doppler_row(s, x));
  rows.push_back(tdcp_row(s, x, anchor));
  rows.push_back(pseudorange_row(s, x, s.satellite2, SatelliteId{GnssSystem::gps, 7}));
  GnssUpdateModel model(rows, s.geometry, anchor, Eigen::Vector3d::Zero());
  ASSERT_EQ(model.rows().size(), rows.size());

  // Stale contents of a larger linearisation are replaced.
  esikf::Linearization out;
  out.residual = Eigen::VectorXd::Constant(9, 7.0);
  out.variance = Eigen::VectorXd::Constant(9, 7.0);
  out.jacobian = Eigen::MatrixXd::Constant(9, 3, 7.0);
  out.columns = {1, 2, 3};
  ASSERT_TRUE(model.linearize(x, true, out));
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  ASSERT_EQ(out.rows(), n);
  ASSERT_EQ(out.variance.size(), n);
  ASSERT_EQ(out.jacobian.rows(), n);
  ASSERT_EQ(out.jacobian.cols(), static_cast<Eigen::Index>(gnss_columns().size()));
  EXPECT_EQ(out.columns, gnss_columns());

  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, s.geometry);
  for (Eigen::Index i = 0; i < n; ++i) {
    const GnssRow& row = rows[static_cast<size_t>(i)];
    EXPECT_EQ(model.rows()[static_cast<size_t>(i)].type, row.type) << "row " << i;
    const RowLinearization lin = linearize_row(row, x, antenna, anchor);
    EXPECT_EQ(out.residual[i], lin.residual) << "row " << i;
    EXPECT_EQ(out.variance[i], lin.variance) << "row " << i;
    EXPECT_TRUE(out.jacobian.row(i) == lin.jacobian) << "row " << i;
  }
  EXPECT_NEAR(out.residual[0], 2.5, 1e-6);
  EXPECT_NEAR(out.residual[1], -0.05, 1e-9);
  EXPECT_NEAR(out.residual[2], 0.02, 1e-6);
  EXPECT_NEAR(out.residual[3], 2.5, 1e-6);

  // The variance is the term's times variance_scale; nothing else depends on the scale.
  EXPECT_DOUBLE_EQ(out.variance[0], 4.0 * rows[0].pseudorange.variance_m2);
  EXPECT_DOUBLE_EQ(out.variance[1], rows[1].doppler.variance_m2s2);
  EXPECT_DOUBLE_EQ(out.variance[2], rows[2].tdcp.variance_m2);
  EXPECT_DOUBLE_EQ(out.variance[3], rows[3].pseudorange.variance_m2);
  GnssRow unscaled = rows[0];
  unscaled.variance_scale = 1.0;
  const RowLinearization lin_unscaled = linearize_row(unscaled, x, antenna, anchor);
  EXPECT_DOUBLE_EQ(lin_unscaled.variance, rows[0].pseudorange.variance_m2);
  EXPECT_EQ(lin_unscaled.residual, out.residual[0]);
  EXPECT_TRUE(lin_unscaled.jacobian == out.jacobian.row(0));

  // Two pseudorange rows of different systems use different clock columns.
  EXPECT_EQ(out.jacobian(0, 12 + 2), 1.0);  // galileo
  EXPECT_EQ(out.jacobian(0, 12 + 0), 0.0);
  EXPECT_EQ(out.jacobian(3, 12 + 0), 1.0);  // gps
  EXPECT_EQ(out.jacobian(3, 12 + 2), 0.0);

  // No data association: reassociate changes nothing.
  esikf::Linearization again;
  ASSERT_TRUE(model.linearize(x, false, again));
  EXPECT_TRUE(again.residual == out.residual);
  EXPECT_TRUE(again.jacobian == out.jacobian);
  EXPECT_TRUE(again.variance == out.variance);
}

// A map whose level follows the state's gravity (GnssFusionOptions::follow_gravity with
// observe_gravity_tilt): the model's rows against central differences of the model's own
// residuals, the anchor re-mapped with the state. A kilometre from G's origin, where the
// gravity's tilt moves the antenna by metres per 1e-3 rad. At a level gravity the gravity
// columns are exact to first order; tilted by 0.02 rad the shortest-arc tilt's own yaw adds
// up to about half the tilt times the length of the G vector the row sees (the documented
// approximation), and nothing more.
void check_following_map(const Eigen::Vector3d& gravity, double relative_tolerance,
                         unsigned seed) {
  Scene s;
  AntennaGeometry geometry = s.geometry;
  geometry.ecef_R_level = s.enu.rotation_from_ecef().transpose() * s.E_R_G;  // the yaw only
  const std::vector<int>& columns = gnss_columns();
  Draw draw(seed);
  for (int trial = 0; trial < kTrials; ++trial) {
    State x = random_state(draw);
    x.p += Eigen::Vector3d(800.0, -500.0, 20.0);
    x.gravity = gravity;
    const gnss::LocalToEcef map = map_to_ecef(x, geometry);
    // The map is the yaw times the gravity's tilt, and its translation the alignment's.
    EXPECT_LT((map.rotation - geometry.ecef_R_level.value() * tilt_to_enu(gravity)).norm(), 1e-15);
    EXPECT_EQ(map.translation, geometry.G_to_ecef.translation);
    const Eigen::Vector3d antenna_G = x.p + x.R * kLeverArm;
    const Eigen::Vector3d anchor_G = antenna_G - Eigen::Vector3d(0.8, -1.1, 0.3);
    gnss::TdcpAnchor anchor = tdcp_anchor(s, x);
    anchor.antenna_ecef = map.rotation * anchor_G + map.translation;
    EXPECT_LT((anchor_through_map(anchor, anchor_G, x, geometry).antenna_ecef - anchor.antenna_ecef)
                  .norm(), 1e-9);
    const std::vector<GnssRow> rows{pseudorange_row(s, x), tdcp_row(s, x, anchor), doppler_row(s, x)};
    GnssUpdateModel model(rows, geometry, anchor, anchor_G);
    esikf::Linearization lin;
    ASSERT_TRUE(model.linearize(x, true, lin));
    const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry);
    const std::optional<AntennaGravityJacobian> following = antenna_gravity_jacobian(x, geometry, anchor_G);
    ASSERT_TRUE(following.has_value());
    const AntennaGravityJacobian& gravity_jacobian = *following;
    for (size_t r = 0; r < rows.size(); ++r) {
      const GnssRow& row = rows[r];
      const Eigen::Index i = static_cast<Eigen::Index>(r);
      // The Doppler model holds its line of sight: what the antenna's move along the tilt does
      // to it is left out of the model and added to the expectation (as in the Doppler test).
      Eigen::RowVector3d d_los = Eigen::RowVector3d::Zero();
      if (row.type == RowType::doppler) {
        const Eigen::Vector3d los = row.doppler.satellite_ecef - antenna.position;
        const double rho = los.norm();
        const Eigen::Vector3d u = los / rho;
        d_los = -(row.doppler.satellite_velocity_ecef - antenna.velocity).transpose() *
                (Eigen::Matrix3d::Identity() - u * u.transpose()) / rho;
      }
      const double magnitude = row.type == RowType::doppler ? 5e3 : 2.5e7;
      // The yaw the shortest arc adds turns the whole G vector the row sees: the antenna's
      // position, its displacement since the anchor, or its velocity.
      const Eigen::Vector3d velocity_G = x.v + x.R * (kGyro - x.gyro_bias).cross(kLeverArm);
      const double seen = row.type == RowType::pseudorange ? antenna_G.norm()
                          : row.type == RowType::tdcp      ? (antenna_G - anchor_G).norm()
                                                           : velocity_G.norm();
      for (size_t k = 0; k < columns.size(); ++k) {
        const Block block = block_of(columns[k]);
        if (block != Block::gravity && row.type == RowType::doppler) continue;  // Doppler test
        const double h = step_of(block, row.type);
        ErrorVector d = ErrorVector::Zero();
        d[columns[k]] = h;
        esikf::Linearization plus, minus;
        ASSERT_TRUE(model.linearize(esikf::boxplus(x, d), true, plus));
        d[columns[k]] = -h;
        ASSERT_TRUE(model.linearize(esikf::boxplus(x, d), true, minus));
        const double numeric = -(plus.residual[i] - minus.residual[i]) / (2.0 * h);
        const Eigen::Index c = static_cast<Eigen::Index>(k);
        double expected = lin.jacobian(i, c);
        if (block == Block::gravity) {
          expected += d_los * gravity_jacobian.position.col(columns[k] - idx::gravity);
        }
        const double curvature = block == Block::gravity ? 2.0 * antenna_G.norm()
                                 : block == Block::rotation ? 2.0 * kLeverArm.norm() : 1e-12;
        const double tolerance = difference_tolerance(magnitude, h, curvature) +
                                 (block == Block::gravity ? relative_tolerance * seen : 0.0);
        EXPECT_NEAR(expected, numeric, tolerance)
            << "row " << r << " column " << columns[k] << " trial " << trial;
      }
    }
    // The gravity columns are of the size the tilt's lever says: a kilometre out, about a
    // metre per milliradian for the position rows; only the displacement since the anchor
    // (under two metres) for TDCP.
    EXPECT_GT(lin.jacobian.row(0).segment<2>(12 + kNumClockSystems + 1).norm(), 100.0);
    EXPECT_LT(lin.jacobian.row(1).segment<2>(12 + kNumClockSystems + 1).norm(), 2.0);
  }
}

TEST(GnssUpdateModel, RowsOfAMapFollowingTheGravityMatchCentralDifferences) {
  {
    // A fixed map: no gravity columns, and the anchor stays as its caller mapped it.
    const Scene s;
    Draw draw(8);
    const State x = random_state(draw);
    const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);
    EXPECT_FALSE(antenna_gravity_jacobian(x, s.geometry, x.p).has_value());
    EXPECT_EQ(anchor_through_map(anchor, x.p, x, s.geometry).antenna_ecef, anchor.antenna_ecef);
  }
  check_following_map(Eigen::Vector3d(0.0, 0.0, -9.81), 1e-6, 6);
  const Eigen::Vector3d tilted = so3::exp(Eigen::Vector3d(0.015, -0.013, 0.0)) * Eigen::Vector3d(0.0, 0.0, -9.81);
  check_following_map(tilted, 0.5 * 0.02, 7);
}

TEST(GnssUpdateModel, EmptyModelHasNothingToSay) {
  const Scene s;
  Draw draw(5);
  const State x = random_state(draw);
  GnssUpdateModel model({}, s.geometry, tdcp_anchor(s, x), Eigen::Vector3d::Zero());
  EXPECT_TRUE(model.rows().empty());
  esikf::Linearization out;
  EXPECT_FALSE(model.linearize(x, true, out));
  EXPECT_FALSE(model.linearize(x, false, out));
}


// ---- the TDCP anchor's uncertainty (a consider block) ----

TEST(GnssUpdateModel, AnchorJacobianMatchesCentralDifferences) {
  const Scene s;
  Draw draw(21);
  for (int trial = 0; trial < kTrials; ++trial) {
    const State x = random_state(draw);
    const AnchorJacobian G = anchor_jacobian(x, s.geometry);
    auto anchor_of = [&](const ErrorVector& d) {
      const State y = esikf::boxplus(x, d);
      Eigen::Matrix<double, kAnchorSize, 1> a;
      a.head<3>() = antenna_in_ecef(y, s.geometry).position;
      a.tail<kNumClockSystems>() = y.clock_bias_m;
      return a;
    };
    for (int j = 0; j < idx::dim; ++j) {
      // ECEF coordinates of ~6e6 m round to ~1e-9 m: steps of 1e-2 rad / 1 m (the antenna is
      // linear in position and the clocks, curved by |lever arm| in rotation).
      const double h = block_of(j) == Block::rotation ? 1e-2 : 1.0;
      ErrorVector d = ErrorVector::Zero();
      d[j] = h;
      const Eigen::Matrix<double, kAnchorSize, 1> numeric =
          (anchor_of(d) - anchor_of(-d)) / (2.0 * h);
      const double tolerance = 1e-8 / h + (block_of(j) == Block::rotation ? kLeverArm.norm() * h * h : 0.0);
      EXPECT_LT((G.col(j) - numeric).cwiseAbs().maxCoeff(), tolerance)
          << "column " << j << " trial " << trial;
    }
  }
}

TEST(GnssUpdateModel, TdcpAnchorEntersThroughTheCurrentLineOfSight) {
  const Scene s;
  Draw draw(22);
  const State x = random_state(draw);
  const gnss::TdcpAnchor anchor = tdcp_anchor(s, x);
  const GnssRow row = tdcp_row(s, x, anchor);
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, s.geometry);
  const RowLinearization lin = linearize_row(row, x, antenna, anchor);
  // d h / d anchor: minus the epoch-k line of sight (central differences), approximated by
  // minus the current one; the difference is the "lever" the row's variance then carries.
  Eigen::RowVector3d numeric;
  for (int k = 0; k < 3; ++k) {
    gnss::TdcpAnchor plus = anchor, minus = anchor;
    plus.antenna_ecef[k] += 1.0;
    minus.antenna_ecef[k] -= 1.0;
    numeric[k] = -(linearize_row(row, x, antenna, plus).residual -
                   linearize_row(row, x, antenna, minus).residual) / 2.0;
  }
  const Eigen::RowVector3d lever = -numeric - (-lin.anchor_jacobian.head<3>());
  EXPECT_GT(lever.norm(), 1e-5);  // the satellite moved ~3 km in the second
  EXPECT_LT(lever.norm(), 1e-3);
  const Eigen::RowVector3d current_sight = gnss::range_gradient(row.tdcp.satellite_ecef, antenna.position);
  EXPECT_LT((lin.anchor_jacobian.head<3>() + current_sight).norm(), 1e-15);
  gnss::ClockBiases unit = gnss::ClockBiases::Zero();
  unit[gnss::clock_index(ClockSystem::beidou)] = -1.0;
  EXPECT_TRUE(lin.anchor_jacobian.tail<kNumClockSystems>() == unit.transpose());
  const Eigen::Matrix3d Pa = Eigen::Vector3d(4.0, 1.0, 9.0).asDiagonal();
  esikf::ConsiderBlock block;
  block.covariance = Eigen::MatrixXd::Identity(kAnchorSize, kAnchorSize);
  block.covariance.topLeftCorner<3, 3>() = Pa;
  block.cross = Eigen::MatrixXd::Zero(idx::dim, kAnchorSize);
  const RowLinearization uncertain = linearize_row(row, x, antenna, anchor, &block);
  EXPECT_NEAR(uncertain.variance - lin.variance, lever * Pa * lever.transpose(), 1e-12);
  EXPECT_EQ(uncertain.residual, lin.residual);
}

// TDCP rows of four satellites at an epoch whose anchor is the state itself (nothing moved):
// they say "no displacement", which is nothing about where the antenna is. Held exact, the
// anchor turns them into an absolute fix with the phase noise.
TEST(GnssUpdateModel, AnUncertainAnchorLeavesTheAbsolutePositionAlone) {
  const Scene s;
  Draw draw(23);
  const State x0 = random_state(draw);
  gnss::TdcpAnchor anchor;
  anchor.antenna_ecef = antenna_in_ecef(x0, s.geometry).position;
  anchor.clock_bias_m = x0.clock_bias_m;
  const std::vector<Eigen::Vector3d> skies = {
      Eigen::Vector3d(7.0e6, -4.0e6, 1.8e7), Eigen::Vector3d(-9.0e6, 6.0e6, 1.6e7),
      Eigen::Vector3d(1.2e7, 9.0e6, 1.3e7), Eigen::Vector3d(-3.0e6, -1.1e7, 1.7e7),
      Eigen::Vector3d(0.5e6, 0.3e6, 2.0e7)};
  std::vector<GnssRow> rows;
  for (size_t k = 0; k < skies.size(); ++k) {
    GnssRow row = tdcp_row(s, x0, anchor);
    row.sat = SatelliteId{GnssSystem::beidou, static_cast<std::uint8_t>(20 + k)};
    row.tdcp.sat = row.sat;
    row.tdcp.satellite_ecef = s.enu.to_ecef(skies[k]);
    row.tdcp.anchor_satellite_ecef = row.tdcp.satellite_ecef;
    row.tdcp.phase_difference_m =
        gnss::predict_tdcp(row.tdcp, anchor, antenna_in_ecef(x0, s.geometry).position, x0.clock_bias_m);
    rows.push_back(row);
  }
  esikf::Covariance P0 = esikf::Covariance::Identity() * 1e-2;
  P0.block<3, 3>(idx::pos, idx::pos) = Eigen::Matrix3d::Identity();
  P0.block<kNumClockSystems, kNumClockSystems>(idx::clock, idx::clock) =
      Eigen::Matrix<double, kNumClockSystems, kNumClockSystems>::Identity() * 4.0;

  State x = x0;
  esikf::Covariance P = P0;
  esikf::ConsiderBlock block = anchor_block(x0, P0, s.geometry);
  GnssUpdateModel uncertain(rows, s.geometry, anchor, Eigen::Vector3d::Zero(), &block);
  ASSERT_TRUE(esikf::iterated_update(x, P, uncertain, esikf::IteratedUpdateOptions{}, &block).applied);
  EXPECT_LT((x.p - x0.p).norm(), 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(P(idx::pos + k, idx::pos + k), 1.0, 1e-3) << k;
  // The state is still the anchor's copy: their errors stay fully correlated.
  const AnchorJacobian G = anchor_jacobian(x, s.geometry);
  EXPECT_LT((block.cross - P * G.transpose()).norm(), 1e-3);

  State x_exact = x0;
  esikf::Covariance P_exact = P0;
  GnssUpdateModel exact(rows, s.geometry, anchor, Eigen::Vector3d::Zero());
  ASSERT_TRUE(esikf::iterated_update(x_exact, P_exact, exact, esikf::IteratedUpdateOptions{}).applied);
  const double exact_trace = P_exact.block<3, 3>(idx::pos, idx::pos).trace();
  EXPECT_LT(exact_trace, 1e-2);  // phase noise 2e-5 m^2 times the geometry's dilution
}

}  // namespace
}  // namespace livgo::fusion
