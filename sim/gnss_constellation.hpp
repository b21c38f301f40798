#pragma once
// The simulator's GNSS constellations as broadcast ephemerides: realistic Walker-like orbital
// planes per system, healthy satellites, clocks and group delays of broadcast magnitude, and
// GPS Klobuchar parameters. The ephemerides ARE the truth orbits: the simulator computes its
// satellite states from them through RTKLIB (rtk::satellite_state), as the estimator will,
// so both see the same orbits by construction.
//
//   system   planes x sats  semi-major axis  inclination  toe every  records
//   GPS      6 x 5          26 559.7 km      55.0 deg     2 h        PRN 1-30, fit 4 h
//   Galileo  3 x 8          29 599.8 km      56.0 deg     10 min     I/NAV (data source 517)
//   BeiDou   3 x 8 (MEO)    27 906.1 km      55.0 deg     1 h (BDT)  C19-C30, C32-C37, C41-C46
//   GLONASS  3 x 8          25 508.0 km      64.8 deg     30 min     slots 1-24, k in [-7, 6]
//
// Eccentricities 0.001-0.01 (GLONASS 0.001-0.002), clocks af0 1e-5..1e-4 s, af1 < 2e-12,
// TGD/BGD < 5 ns, URA 2 m. Consecutive Keplerian records of a satellite describe one continuous
// orbit (mean anomaly, node, inclination and clock advanced by their rates), so switching record
// changes the position by < 0.2 mm (GLONASS < 2 mm: RTKLIB integrates with 60 s steps). GLONASS
// records are state vectors at toe (UTC hh:15 and hh:45, as RINEX readers round toe to 15 min of
// UTC) integrated from one Keplerian start with the same J2 force model RTKLIB's geph2pos
// integrates, luni-solar acceleration 0. Every value is rounded to what a RINEX 3 navigation file
// holds (rtk::rinex_nav_value), so the written gnss.nav gives rnx2rtkp bit-identical ephemerides.
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/time.hpp"

namespace livgo::sim {

struct GnssConstellationOptions {
  std::vector<std::string> systems{"G", "R", "E", "C"};  // RINEX letters
  long long seed = 1;
  // Scenario start (UTC, "YYYY-MM-DDTHH:MM:SS[.s]Z"): the orbits' reference epoch.
  std::string epoch = "2024-06-01T00:00:00Z";
  // Span from the epoch the ephemerides must cover, s.
  double duration_s = 3600.0;

  void bind(ConfigSection& s);
};

struct GnssConstellation {
  std::vector<rtk::KeplerEphemeris> kepler;  // GPS, Galileo, BeiDou
  std::vector<rtk::GlonassEphemeris> glonass;
  rtk::KlobucharParameters klobuchar;
};

// Throws Error on an unknown system letter, a malformed epoch or a non-positive duration.
// Deterministic for a seed.
GnssConstellation generate_constellation(const GnssConstellationOptions& options);

// The options' epoch as GPST. Throws Error when malformed.
Time constellation_epoch(const GnssConstellationOptions& options);

// "G" "R" "E" "C" -> systems (the simulator supports these four). Throws Error naming `key`
// for anything else.
std::vector<GnssSystem> parse_gnss_systems(const std::vector<std::string>& letters,
                                           const std::string& key);

}  // namespace livgo::sim
