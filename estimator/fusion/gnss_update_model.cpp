#include "estimator/fusion/gnss_update_model.hpp"

#include "core/lie.hpp"
#include "estimator/fusion/enu_alignment.hpp"

namespace livgo::fusion {

namespace idx = esikf::idx;

namespace {
// Positions of the blocks inside gnss_columns().
constexpr int kRot = 0, kPos = 3, kVel = 6, kGyroBias = 9, kClock = 12,
              kDrift = 12 + kNumClockSystems, kGravity = kDrift + 1, kColumns = kGravity + 2;
}  // namespace

const std::vector<int>& gnss_columns() {
  static const std::vector<int> columns = [] {
    std::vector<int> c;
    for (int i = 0; i < 3; ++i) c.push_back(idx::rot + i);
    for (int i = 0; i < 3; ++i) c.push_back(idx::pos + i);
    for (int i = 0; i < 3; ++i) c.push_back(idx::vel + i);
    for (int i = 0; i < 3; ++i) c.push_back(idx::gyro_bias + i);
    for (int i = 0; i < kNumClockSystems; ++i) c.push_back(idx::clock + i);
    c.push_back(idx::drift);
    for (int i = 0; i < 2; ++i) c.push_back(idx::gravity + i);
    return c;
  }();
  return columns;
}

gnss::LocalToEcef map_to_ecef(const esikf::State& x, const AntennaGeometry& geometry) {
  if (!geometry.ecef_R_level) return geometry.G_to_ecef;
  gnss::LocalToEcef map = geometry.G_to_ecef;
  map.rotation = *geometry.ecef_R_level * tilt_to_enu(x.gravity);
  return map;
}

gnss::AntennaKinematics antenna_in_ecef(const esikf::State& x, const AntennaGeometry& geometry) {
  const Eigen::Vector3d omega = geometry.gyro - x.gyro_bias;
  return gnss::to_ecef(gnss::antenna_kinematics(x.R, x.p, x.v, omega, geometry.lever_arm),
                       map_to_ecef(x, geometry));
}

std::optional<AntennaGravityJacobian> antenna_gravity_jacobian(
    const esikf::State& x, const AntennaGeometry& geometry, const Eigen::Vector3d& anchor_antenna_G) {
  if (!geometry.ecef_R_level) return std::nullopt;
  AntennaGravityJacobian J;
  const Eigen::Matrix3d A = map_to_ecef(x, geometry).rotation;
  const Eigen::Matrix<double, 3, 2> B = esikf::s2_basis(x.gravity);
  const Eigen::Vector3d omega = geometry.gyro - x.gyro_bias;
  const Eigen::Vector3d position_G = x.p + x.R * geometry.lever_arm;
  const Eigen::Vector3d velocity_G = x.v + x.R * omega.cross(geometry.lever_arm);
  J.position = A * hat(position_G) * B;
  J.velocity = A * hat(velocity_G) * B;
  J.anchor = A * hat(anchor_antenna_G) * B;
  return J;
}

gnss::TdcpAnchor anchor_through_map(const gnss::TdcpAnchor& anchor,
                                    const Eigen::Vector3d& anchor_antenna_G,
                                    const esikf::State& x, const AntennaGeometry& geometry) {
  if (!geometry.ecef_R_level) return anchor;
  const gnss::LocalToEcef map = map_to_ecef(x, geometry);
  gnss::TdcpAnchor out = anchor;
  out.antenna_ecef = map.rotation * anchor_antenna_G + map.translation;
  return out;
}

AnchorJacobian anchor_jacobian(const esikf::State& x, const AntennaGeometry& geometry) {
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry);
  AnchorJacobian G = AnchorJacobian::Zero();
  G.block<3, 3>(0, idx::rot) = antenna.dposition_drotation;
  G.block<3, 3>(0, idx::pos) = antenna.dposition_dposition;
  G.block<kNumClockSystems, kNumClockSystems>(3, idx::clock).setIdentity();
  return G;
}

esikf::ConsiderBlock anchor_block(const esikf::State& x, const esikf::Covariance& P,
                                  const AntennaGeometry& geometry) {
  const AnchorJacobian G = anchor_jacobian(x, geometry);
  esikf::ConsiderBlock block;
  block.cross = P * G.transpose();
  block.covariance = G * block.cross;
  block.covariance = 0.5 * (block.covariance + block.covariance.transpose()).eval();
  return block;
}

RowLinearization linearize_row(const GnssRow& row, const esikf::State& x,
                               const gnss::AntennaKinematics& antenna,
                               const gnss::TdcpAnchor& anchor,
                               const esikf::ConsiderBlock* anchor_block,
                               const AntennaGravityJacobian* gravity) {
  RowLinearization out;
  out.jacobian = Eigen::Matrix<double, 1, Eigen::Dynamic>::Zero(1, kColumns);
  // Position-type rows (pseudorange, TDCP) share the antenna-position chain.
  auto position_row = [&](const Eigen::RowVector3d& d_position, const gnss::ClockRow& d_clock) {
    out.jacobian.block<1, 3>(0, kRot) = d_position * antenna.dposition_drotation;
    out.jacobian.block<1, 3>(0, kPos) = d_position * antenna.dposition_dposition;
    out.jacobian.block<1, kNumClockSystems>(0, kClock) = d_clock;
  };
  switch (row.type) {
    case RowType::pseudorange: {
      const auto lin = gnss::linearize_pseudorange(row.pseudorange, antenna.position, x.clock_bias_m);
      position_row(lin.d_position, lin.d_clock);
      if (gravity) out.jacobian.block<1, 2>(0, kGravity) = lin.d_position * gravity->position;
      out.residual = lin.residual_m;
      out.variance = lin.variance_m2;
      break;
    }
    case RowType::tdcp: {
      const auto lin = gnss::linearize_tdcp(row.tdcp, anchor, antenna.position, x.clock_bias_m);
      position_row(lin.d_position, lin.d_clock);
      // The anchor goes through the same map, seen along its own epoch's line of sight.
      if (gravity) {
        out.jacobian.block<1, 2>(0, kGravity) =
            lin.d_position * gravity->position -
            gnss::range_gradient(row.tdcp.anchor_satellite_ecef, anchor.antenna_ecef) *
                gravity->anchor;
      }
      out.anchor_jacobian.head<3>() = -lin.d_position;
      out.anchor_jacobian.tail<kNumClockSystems>() = -lin.d_clock;
      out.residual = lin.residual_m;
      out.variance = lin.variance_m2;
      if (anchor_block && anchor_block->size() == kAnchorSize) {
        const Eigen::RowVector3d lever =
            gnss::range_gradient(row.tdcp.anchor_satellite_ecef, anchor.antenna_ecef) -
            lin.d_position;
        out.variance += lever * anchor_block->covariance.topLeftCorner<3, 3>() * lever.transpose();
      }
      break;
    }
    case RowType::doppler: {
      const auto lin = gnss::linearize_doppler(row.doppler, antenna.position, antenna.velocity,
                                               x.clock_drift_mps);
      out.jacobian.block<1, 3>(0, kRot) = lin.d_velocity * antenna.dvelocity_drotation;
      out.jacobian.block<1, 3>(0, kVel) = lin.d_velocity * antenna.dvelocity_dvelocity;
      // omega = gyro - b_g: d/d b_g = -d/d omega.
      out.jacobian.block<1, 3>(0, kGyroBias) = -lin.d_velocity * antenna.dvelocity_domega;
      out.jacobian(0, kDrift) = lin.d_drift;
      if (gravity) out.jacobian.block<1, 2>(0, kGravity) = lin.d_velocity * gravity->velocity;
      out.residual = lin.residual_mps;
      out.variance = lin.variance_m2s2;
      break;
    }
  }
  out.variance *= row.variance_scale;
  return out;
}

bool GnssUpdateModel::linearize(const esikf::State& x, bool /*reassociate*/,
                                esikf::Linearization& out) {
  if (rows_.empty()) return false;
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry_);
  const gnss::TdcpAnchor anchor = anchor_through_map(anchor_, anchor_antenna_G_, x, geometry_);
  const auto gravity = antenna_gravity_jacobian(x, geometry_, anchor_antenna_G_);
  const int n = static_cast<int>(rows_.size());
  out.residual.resize(n);
  out.variance.resize(n);
  out.jacobian.resize(n, kColumns);
  out.columns = gnss_columns();
  const bool uncertain_anchor = anchor_block_ && anchor_block_->size() == kAnchorSize;
  if (uncertain_anchor) {
    out.consider_jacobian.setZero(n, kAnchorSize);
  } else {
    out.consider_jacobian.resize(0, 0);
  }
  for (int i = 0; i < n; ++i) {
    const RowLinearization lin =
        linearize_row(rows_[static_cast<size_t>(i)], x, antenna, anchor, anchor_block_,
                      gravity ? &*gravity : nullptr);
    out.residual[i] = lin.residual;
    out.variance[i] = lin.variance;
    out.jacobian.row(i) = lin.jacobian;
    if (uncertain_anchor) out.consider_jacobian.row(i) = lin.anchor_jacobian;
  }
  return true;
}

}  // namespace livgo::fusion
