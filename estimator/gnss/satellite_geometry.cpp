#include "estimator/gnss/satellite_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace livgo::gnss {

namespace {
constexpr double kSagnacFactor = rtk::kEarthRotationRate / kSpeedOfLight;
}  // namespace

std::optional<SatelliteAtTransmission> satellite_at_transmission(const rtk::Navigation& navigation,
                                                                 SatelliteId sat,
                                                                 Time receive_time_tag,
                                                                 double pseudorange_m,
                                                                 int clock_iterations) {
  if (!std::isfinite(pseudorange_m) || pseudorange_m <= 0.0) return std::nullopt;
  // Signal time on the satellite's clock; the satellite clock is evaluated there first, as
  // ephclk does, then the state at the corrected GPST instant. RTKLIB is evaluated once: the
  // clock correction moves the instant by dts (under a millisecond), over which the orbit and
  // clock are linear to far below a micrometre (0.5 a dts^2 < 1e-6 m), so the state is carried
  // there with its velocity and drift. Each RTKLIB evaluation formats several time strings for
  // its (disabled) trace calls, which was most of a GNSS epoch's cost.
  const Time signal_time = receive_time_tag.add_seconds(-pseudorange_m / kSpeedOfLight);
  const std::optional<rtk::SatelliteState> at_signal =
      rtk::satellite_state(navigation, sat, signal_time, receive_time_tag);
  if (!at_signal) return std::nullopt;
  double dts = at_signal->clock_bias_s;
  for (int i = 1; i < std::max(1, clock_iterations); ++i) {
    dts = at_signal->clock_bias_s - at_signal->clock_drift_sps * dts;  // dts at signal - dts
  }
  SatelliteAtTransmission out;
  out.transmit_time = signal_time.add_seconds(-dts);
  const double dt = diff_seconds(out.transmit_time, signal_time);  // -dts, to the nanosecond
  out.state = *at_signal;
  out.state.position_ecef += at_signal->velocity_ecef * dt;
  out.state.clock_bias_s += at_signal->clock_drift_sps * dt;
  return out;
}

std::optional<LineOfSight> line_of_sight(const Eigen::Vector3d& satellite_ecef,
                                         const Eigen::Vector3d& receiver_ecef) {
  LineOfSight out;
  out.range_m = rtk::geometric_range_m(satellite_ecef, receiver_ecef, &out.unit);
  if (out.range_m <= 0.0) return std::nullopt;
  out.look = rtk::azimuth_elevation(receiver_ecef, satellite_ecef);
  return out;
}

double sagnac_range_m(const Eigen::Vector3d& satellite_ecef, const Eigen::Vector3d& receiver_ecef) {
  return (satellite_ecef - receiver_ecef).norm() +
         kSagnacFactor *
             (satellite_ecef.x() * receiver_ecef.y() - satellite_ecef.y() * receiver_ecef.x());
}

Eigen::RowVector3d range_gradient(const Eigen::Vector3d& satellite_ecef,
                                  const Eigen::Vector3d& receiver_ecef) {
  const Eigen::Vector3d unit = (satellite_ecef - receiver_ecef).normalized();
  return Eigen::RowVector3d(-unit.x() - kSagnacFactor * satellite_ecef.y(),
                            -unit.y() + kSagnacFactor * satellite_ecef.x(), -unit.z());
}

double sagnac_range_rate_mps(const Eigen::Vector3d& satellite_ecef,
                             const Eigen::Vector3d& satellite_velocity_ecef,
                             const Eigen::Vector3d& receiver_ecef,
                             const Eigen::Vector3d& receiver_velocity_ecef) {
  const Eigen::Vector3d unit = (satellite_ecef - receiver_ecef).normalized();
  const Eigen::Vector3d& rs = satellite_ecef;
  const Eigen::Vector3d& vs = satellite_velocity_ecef;
  const Eigen::Vector3d& rr = receiver_ecef;
  const Eigen::Vector3d& vr = receiver_velocity_ecef;
  return unit.dot(vs - vr) +
         kSagnacFactor * (vs.x() * rr.y() + rs.x() * vr.y() - vs.y() * rr.x() - rs.y() * vr.x());
}

namespace {
double light_time_rate_factor(const Eigen::Vector3d& satellite_ecef,
                              const Eigen::Vector3d& satellite_velocity_ecef,
                              const Eigen::Vector3d& receiver_ecef) {
  const Eigen::Vector3d unit = (satellite_ecef - receiver_ecef).normalized();
  return 1.0 / (1.0 + unit.dot(satellite_velocity_ecef) / kSpeedOfLight);
}
}  // namespace

double received_range_rate_mps(const Eigen::Vector3d& satellite_ecef,
                               const Eigen::Vector3d& satellite_velocity_ecef,
                               const Eigen::Vector3d& receiver_ecef,
                               const Eigen::Vector3d& receiver_velocity_ecef) {
  return light_time_rate_factor(satellite_ecef, satellite_velocity_ecef, receiver_ecef) *
         sagnac_range_rate_mps(satellite_ecef, satellite_velocity_ecef, receiver_ecef,
                               receiver_velocity_ecef);
}

Eigen::RowVector3d range_rate_velocity_gradient(const Eigen::Vector3d& satellite_ecef,
                                                const Eigen::Vector3d& satellite_velocity_ecef,
                                                const Eigen::Vector3d& receiver_ecef) {
  // The Sagnac rate's receiver-velocity part, (OMGE/c)(xs vyr - ys vxr), is range_gradient's.
  return light_time_rate_factor(satellite_ecef, satellite_velocity_ecef, receiver_ecef) *
         range_gradient(satellite_ecef, receiver_ecef);
}

}  // namespace livgo::gnss
