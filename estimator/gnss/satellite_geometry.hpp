#pragma once
// Where a satellite was when it sent the signal a receiver tagged at time t, and the geometry
// from a receiver position to it, as RTKLIB's pntpos computes them (satposs, geodist, satazel),
// and the range rate as the time derivative of that range. Orbits, clocks and look angles come
// from the RTKLIB adapter.
#include <Eigen/Core>
#include <optional>

#include "core/gnss.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/rtklib/satellite_states.hpp"
#include "core/time.hpp"

namespace livgo::gnss {

// The satellite at signal transmission. Its position is in the ECEF frame of the transmission
// instant; the range functions below add the earth rotation during the flight (Sagnac).
struct SatelliteAtTransmission {
  Time transmit_time;  // GPST
  rtk::SatelliteState state;
};

// satposs: t_tx = t_tag - P/c - dts(t_tx). The receiver clock error cancels because both the
// tag and P contain it. pntpos refines dts once; `clock_iterations` >= 1 refinements (the
// second changes t_tx by dts * drift, far below a nanosecond). The ephemeris is the one
// RTKLIB selects for the tag, as in pntpos. nullopt without a valid ephemeris or when the
// pseudorange is not finite and positive.
std::optional<SatelliteAtTransmission> satellite_at_transmission(const rtk::Navigation& navigation,
                                                                 SatelliteId sat,
                                                                 Time receive_time_tag,
                                                                 double pseudorange_m,
                                                                 int clock_iterations = 2);

// Geometry from a receiver to a satellite position at transmission.
struct LineOfSight {
  double range_m = 0.0;                            // |rs - rr| + Sagnac term (RTKLIB geodist)
  Eigen::Vector3d unit = Eigen::Vector3d::Zero();  // receiver -> satellite, ECEF
  rtk::AzEl look;
};

// nullopt for a satellite position inside the earth (geodist rejects it).
std::optional<LineOfSight> line_of_sight(const Eigen::Vector3d& satellite_ecef,
                                         const Eigen::Vector3d& receiver_ecef);

// Sagnac-corrected range only (no look angles, no RTKLIB lock for azel).
double sagnac_range_m(const Eigen::Vector3d& satellite_ecef, const Eigen::Vector3d& receiver_ecef);

// d range / d receiver ECEF position: -unit plus the gradient of the Sagnac term
// (OMGE/c) (-ys, xs, 0), exact for the range above.
Eigen::RowVector3d range_gradient(const Eigen::Vector3d& satellite_ecef,
                                  const Eigen::Vector3d& receiver_ecef);

// Range rate: the time derivative of sagnac_range_m, unit . (vs - vr) + (OMGE/c)(vxs yr + xs vyr
// - vys xr - ys vxr). RTKLIB 2.4.3's resdop adds this Sagnac rate with the opposite sign
// (tomojitakasu/RTKLIB#764; about 5 mm/s); the derivative is what the Doppler measures and
// what the simulator's Doppler is.
double sagnac_range_rate_mps(const Eigen::Vector3d& satellite_ecef,
                             const Eigen::Vector3d& satellite_velocity_ecef,
                             const Eigen::Vector3d& receiver_ecef,
                             const Eigen::Vector3d& receiver_velocity_ecef);

// What a Doppler measures: the rate of the received signal's range over receive time. The
// signal left when the satellite was at rs(t - tau), and tau = range / c shrinks as the range
// does, so over receive time the satellite's part moves (1 - d tau / dt) times as fast:
// rate = sagnac_range_rate_mps / (1 + unit . vs / c), about range_rate^2 / c less (up to
// 2 mm/s, most for low satellites; left out, the simulated logs' Doppler velocities sat
// 1-2 mm/s low in height).
double received_range_rate_mps(const Eigen::Vector3d& satellite_ecef,
                               const Eigen::Vector3d& satellite_velocity_ecef,
                               const Eigen::Vector3d& receiver_ecef,
                               const Eigen::Vector3d& receiver_velocity_ecef);

// d received_range_rate_mps / d receiver velocity.
Eigen::RowVector3d range_rate_velocity_gradient(const Eigen::Vector3d& satellite_ecef,
                                                const Eigen::Vector3d& satellite_velocity_ecef,
                                                const Eigen::Vector3d& receiver_ecef);

}  // namespace livgo::gnss
