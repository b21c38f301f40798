#pragma once
// Satellite positions, velocities and clocks from broadcast ephemerides as RTKLIB computes them
// (satpos, EPHOPT_BRDC), plus the per-signal quantities derived from the same ephemerides.
// The simulator's observables and the GNSS engine's models both come from here, so they see
// the same orbits by construction.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

struct SatelliteState {
  SatelliteId sat;
  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();  // m, at transmission time
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();  // m/s (RTKLIB: 1 ms difference)
  double clock_bias_s = 0.0;     // incl. relativistic correction, excl. TGD/BGD
  double clock_drift_sps = 0.0;  // s/s
  double variance_m2 = 0.0;      // orbit + clock variance from URA/SISA
  int health_flags = 0;          // the broadcast health word (RTKLIB's svh)
  // Usable as RTKLIB's satexclude judges it: no health bit set, except that QZSS's bit 0 (the
  // L1C/B signal's health, formerly LEX) says nothing about the satellite.
  bool healthy() const {
    return (sat.system == GnssSystem::qzss ? health_flags & 0xFE : health_flags) == 0;
  }
};

// The state at `transmit_time` (GPST) from the ephemeris RTKLIB selects for `ephemeris_time`
// (its teph: pntpos passes the epoch's receiver time tag; pass the same to use the same
// ephemeris). nullopt when RTKLIB has no valid ephemeris (none within MAXDTOE, or a Galileo
// toe not yet in the past). Evaluated with RTKLIB b34's formulas without calling satpos
// (core/rtklib/broadcast_orbit.hpp; SBAS still goes through satpos). Holds rtklib_mutex().
std::optional<SatelliteState> satellite_state(const Navigation& navigation, SatelliteId sat,
                                              Time transmit_time, Time ephemeris_time);
inline std::optional<SatelliteState> satellite_state(const Navigation& navigation, SatelliteId sat,
                                                     Time transmit_time) {
  return satellite_state(navigation, sat, transmit_time, transmit_time);
}

// Reference implementation, for tests: the same through RTKLIB's satpos(EPHOPT_BRDC) itself
// (slow: it formats time strings for its trace calls). Holds rtklib_mutex().
std::optional<SatelliteState> rtklib_satellite_state(const Navigation& navigation, SatelliteId sat,
                                                     Time transmit_time, Time ephemeris_time);

// Every satellite with at least one ephemeris, sorted.
std::vector<SatelliteId> satellites_in(const Navigation& navigation);

// Carrier frequency of a signal (RINEX 3 code without the type letter, "1C", "7Q", ...),
// GLONASS FDMA channel from the navigation data; 0 when unknown (RTKLIB sat2freq).
double signal_frequency_hz(const Navigation& navigation, SatelliteId sat, std::array<char, 2> code);

// The satellite's group delay contained in the pseudorange of this signal, m, from the
// broadcast TGD/BGD (RTKLIB gettgd: first record of the satellite). On the first band it is
// what pntpos removes (GPS L1 TGD, Galileo E1 BGD(E1,E5b) for I/NAV, BeiDou B1I TGD1);
// on the second band it is gamma*TGD (GPS L2), gamma*BGD (Galileo E5b), TGD2 (BeiDou B2I),
// so that the iono-free combination RTKLIB forms is free of it. GLONASS: from dtaun.
double satellite_code_bias_m(const Navigation& navigation, SatelliteId sat,
                             std::array<char, 2> code);

// Geometric range with the Sagnac (earth rotation) correction, exactly RTKLIB's geodist:
// |rs - rr| + OMGE (xs yr - ys xr) / c. `line_of_sight` receives the unit vector rr -> rs.
// Returns a negative value for a satellite position inside the earth.
double geometric_range_m(const Eigen::Vector3d& satellite_ecef,
                         const Eigen::Vector3d& receiver_ecef,
                         Eigen::Vector3d* line_of_sight = nullptr);

// Earth rotation rate RTKLIB uses in geodist (IS-GPS-200), rad/s.
constexpr double kEarthRotationRate = 7.2921151467e-5;

}  // namespace livgo::rtk
