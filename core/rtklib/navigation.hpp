#pragma once
// Broadcast ephemerides between plain values (core/rtklib/ephemeris.hpp) and RTKLIB's nav_t:
// the simulator builds its Navigation from the ephemerides it generates, the bag writer and
// reader carry them as plain values.
//
// RTKLIB 2.4.3 b34 conventions kept in eph_t, which these functions follow:
// - toe, toc, ttr are GPST instants for every system (BeiDou's BDT ones converted).
// - eph_t.week / eph_t.toes are in the system's own week: GPS week for GPS, QZSS and IRNSS;
//   for Galileo also the GPS week (RINEX 3 writes the Galileo week continuous with GPS, and
//   RTKLIB's reader stores it as is); for BeiDou the BDT week (GPS week - 1356) and BDT
//   seconds of week (BDT = GPST - 14 s). eph2pos uses toes in the node longitude, so for
//   BeiDou it must be the BDT value.
// - GLONASS: toe/tof in GPST, taun with RTKLIB's sign (clock = -taun + gamn * dt).
#include <vector>

#include "core/gnss.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

// Builds a Navigation. The week and toe_tow of each KeplerEphemeris are derived from its toe
// (GPST) by ephemeris_week_tow() and the given values ignored, so eph_t can never hold a week
// inconsistent with toe. Records are sorted and de-duplicated as RINEX reading does (uniqnav).
// Throws Error for a satellite RTKLIB cannot number or a GLONASS channel outside [-7, 6].
Navigation make_navigation(const std::vector<KeplerEphemeris>& kepler,
                           const std::vector<GlonassEphemeris>& glonass,
                           const KlobucharParameters& klobuchar);

// The records back out of a Navigation, in its order (time-sorted, as uniqnav leaves them).
std::vector<KeplerEphemeris> kepler_ephemerides(const Navigation& navigation);
std::vector<GlonassEphemeris> glonass_ephemerides(const Navigation& navigation);
// GPS broadcast ionosphere parameters (all zero when the navigation data had none).
KlobucharParameters klobuchar_parameters(const Navigation& navigation);

// Week and seconds of week of a GPST instant in the time scale RTKLIB keeps the ephemeris
// week/toes of `system` in (see above): BDT for BeiDou, GPST for the others.
WeekTow ephemeris_week_tow(GnssSystem system, Time gpst);

// The value a RINEX navigation file written by RTKLIB gives back for `value`: its writer keeps
// `significant_digits` digits (12 for ephemeris fields, 4 for the header's ionosphere
// parameters), its reader parses them with sscanf. Ephemerides rounded with this survive a
// RINEX round trip bit for bit, so rnx2rtkp sees exactly the orbits the simulator used.
double rinex_nav_value(double value, int significant_digits = 12);

}  // namespace livgo::rtk
