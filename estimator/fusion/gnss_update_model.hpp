#pragma once
// The GNSS measurement model of the ESIKF (paper, "GNSS Update"): the GNSS engine's
// pseudorange, Doppler and fixed-anchor TDCP models (estimator/gnss/measurement_models.hpp)
// evaluated at the antenna of a body state in G, mapped to ECEF by the alignment E_T_G. One
// row per accepted measurement; the iterated update stacks them with the state's rotation,
// position, velocity, gyro bias (through the lever arm's omega x t), clock, drift and (when
// E_T_G's level follows the state's gravity) gravity columns.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "estimator/esikf/iterated_update.hpp"
#include "estimator/gnss/measurement_models.hpp"

namespace livgo::fusion {

enum class RowType : std::uint8_t { pseudorange, doppler, tdcp };

// One measurement of one satellite with everything but the receiver state.
struct GnssRow {
  RowType type = RowType::pseudorange;
  SatelliteId sat;
  gnss::PseudorangeTerm pseudorange;  // type pseudorange
  gnss::DopplerTerm doppler;          // type doppler
  gnss::TdcpTerm tdcp;                // type tdcp
  double variance_scale = 1.0;        // times the term's variance (code correlation, ...)
};

// What maps a body state to the antenna in ECEF at the epoch.
struct AntennaGeometry {
  gnss::LocalToEcef G_to_ecef;
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();  // I_t_r
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();       // measured rate at the epoch (bias not removed)
  // When set, G's level is the state's own gravity (GnssFusionOptions::follow_gravity): the
  // map's rotation is ecef_R_level * tilt_to_enu(x.gravity) at every linearisation, and the
  // rows get gravity columns. Positions far from G's origin then observe the gravity's tilt
  // (a kilometre out, a milliradian is a metre of height), which IMU and LiDAR alone confuse
  // with an accelerometer bias in straight flight. ecef_R_level: ECEF <- ENU times the
  // alignment's yaw (and tilt correction); G_to_ecef.translation stays as given.
  std::optional<Eigen::Matrix3d> ecef_R_level;
};

// G -> ECEF for state x: geometry.G_to_ecef, or with its rotation from x's gravity.
gnss::LocalToEcef map_to_ecef(const esikf::State& x, const AntennaGeometry& geometry);

// Antenna position and velocity of state x in ECEF with their Jacobians (gnss::to_ecef).
gnss::AntennaKinematics antenna_in_ecef(const esikf::State& x, const AntennaGeometry& geometry);

// d (antenna position, velocity in ECEF) / d gravity error (S2, 2 columns) when the map follows
// the gravity; nothing otherwise (the rows' gravity columns stay zero). For a G-frame vector v mapped as A(g) v with
// A(Exp(B d) g) ~ A(g) Exp(-B d): d/dd = A hat(v) B. First order exact at a level gravity; the
// shortest-arc tilt's yaw adds a relative error of about half the tilt (mrad here).
struct AntennaGravityJacobian {
  Eigen::Matrix<double, 3, 2> position = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Matrix<double, 3, 2> velocity = Eigen::Matrix<double, 3, 2>::Zero();
  // Of the TDCP anchor's antenna (its G position mapped through the same map).
  Eigen::Matrix<double, 3, 2> anchor = Eigen::Matrix<double, 3, 2>::Zero();
};
std::optional<AntennaGravityJacobian> antenna_gravity_jacobian(
    const esikf::State& x, const AntennaGeometry& geometry, const Eigen::Vector3d& anchor_antenna_G);

// The error-state columns every GNSS row may touch, in the Linearization's order.
const std::vector<int>& gnss_columns();

// The TDCP anchor's error: antenna position in ECEF (3), then the clocks (kNumClockSystems).
constexpr int kAnchorSize = 3 + kNumClockSystems;
using AnchorJacobian = Eigen::Matrix<double, kAnchorSize, esikf::idx::dim>;
// d anchor / d error state of the state the anchor is taken from.
AnchorJacobian anchor_jacobian(const esikf::State& x, const AntennaGeometry& geometry);
// The anchor taken from state x (covariance P) as a consider block: its covariance and its
// cross-covariance with the state, which propagation and later updates carry on (without it
// the fixed anchor is exact, and every TDCP epoch collapses the position covariance to the
// phase noise: the paper's form, in which pseudoranges then hardly move the position).
esikf::ConsiderBlock anchor_block(const esikf::State& x, const esikf::Covariance& P,
                                  const AntennaGeometry& geometry);

// Residual, Jacobian row (over gnss_columns()) and variance of one row at state x.
struct RowLinearization {
  double residual = 0.0;
  Eigen::Matrix<double, 1, Eigen::Dynamic> jacobian;
  double variance = 1.0;
  // d h / d anchor error (TDCP rows; zero for the others).
  Eigen::Matrix<double, 1, kAnchorSize> anchor_jacobian = Eigen::Matrix<double, 1, kAnchorSize>::Zero();
};
// With the anchor's uncertainty (its consider block) a TDCP row's variance also carries the
// change of the line of sight since the anchor (the anchor enters through the current one,
// see the GNSS-only filter's TDCP rows for why).
// gravity: the rows' gravity columns (antenna_gravity_jacobian); null leaves them zero.
RowLinearization linearize_row(const GnssRow& row, const esikf::State& x,
                               const gnss::AntennaKinematics& antenna,
                               const gnss::TdcpAnchor& anchor,
                               const esikf::ConsiderBlock* anchor_block = nullptr,
                               const AntennaGravityJacobian* gravity = nullptr);

// The TDCP anchor with its ECEF antenna taken through state x's map when that map follows the
// gravity (TDCP compares two antenna positions of the state, so both go through the same
// G -> ECEF); otherwise the anchor as given (its caller mapped it through the fixed map).
gnss::TdcpAnchor anchor_through_map(const gnss::TdcpAnchor& anchor,
                                    const Eigen::Vector3d& anchor_antenna_G,
                                    const esikf::State& x, const AntennaGeometry& geometry);

class GnssUpdateModel : public esikf::MeasurementModel {
 public:
  // anchor_antenna_G: the anchor's antenna in G (re-mapped with the state's gravity when the
  // geometry follows it). anchor_block: the anchor's uncertainty (the consider block the
  // update is given); null holds the anchor exact.
  GnssUpdateModel(std::vector<GnssRow> rows, AntennaGeometry geometry, gnss::TdcpAnchor anchor,
                  const Eigen::Vector3d& anchor_antenna_G,
                  const esikf::ConsiderBlock* anchor_block = nullptr)
      : rows_(std::move(rows)), geometry_(std::move(geometry)), anchor_(std::move(anchor)),
        anchor_antenna_G_(anchor_antenna_G), anchor_block_(anchor_block) {}
  bool linearize(const esikf::State& x, bool reassociate, esikf::Linearization& out) override;
  const std::vector<GnssRow>& rows() const { return rows_; }

 private:
  std::vector<GnssRow> rows_;
  AntennaGeometry geometry_;
  gnss::TdcpAnchor anchor_;
  Eigen::Vector3d anchor_antenna_G_;
  const esikf::ConsiderBlock* anchor_block_ = nullptr;
};

}  // namespace livgo::fusion
