#pragma once
// The GNSS measurement model of the ESIKF (paper, "GNSS Update"): the GNSS engine's
// pseudorange, Doppler and fixed-anchor TDCP models (estimator/gnss/measurement_models.hpp)
// evaluated at the antenna of a body state in G, mapped to ECEF by the alignment E_T_G. One
// row per accepted measurement; the iterated update stacks them with the state's rotation,
// position, velocity, gyro bias (through the lever arm's omega x t), clock and drift columns.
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
};

// Antenna position and velocity of state x in ECEF with their Jacobians (gnss::to_ecef).
gnss::AntennaKinematics antenna_in_ecef(const esikf::State& x, const AntennaGeometry& geometry);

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
RowLinearization linearize_row(const GnssRow& row, const esikf::State& x,
                               const gnss::AntennaKinematics& antenna,
                               const gnss::TdcpAnchor& anchor,
                               const esikf::ConsiderBlock* anchor_block = nullptr);

class GnssUpdateModel : public esikf::MeasurementModel {
 public:
  // anchor_block: the anchor's uncertainty (the consider block the update is given); null
  // holds the anchor exact.
  GnssUpdateModel(std::vector<GnssRow> rows, AntennaGeometry geometry, gnss::TdcpAnchor anchor,
                  const esikf::ConsiderBlock* anchor_block = nullptr)
      : rows_(std::move(rows)), geometry_(std::move(geometry)), anchor_(std::move(anchor)),
        anchor_block_(anchor_block) {}
  bool linearize(const esikf::State& x, bool reassociate, esikf::Linearization& out) override;
  const std::vector<GnssRow>& rows() const { return rows_; }

 private:
  std::vector<GnssRow> rows_;
  AntennaGeometry geometry_;
  gnss::TdcpAnchor anchor_;
  const esikf::ConsiderBlock* anchor_block_ = nullptr;
};

}  // namespace livgo::fusion
