#pragma once
// Satellite states from broadcast ephemerides, evaluated here with RTKLIB 2.4.3 b34's formulas
// and selection rules (satpos with EPHOPT_BRDC: ephpos, seleph/selgeph, eph2pos, geph2pos)
// instead of by calling satpos. Same numbers, to rounding; the reason is speed: every RTKLIB
// call above formats time strings for its trace() calls even when tracing is off, which was
// about a third of a GNSS filter epoch. Internal to core/rtklib: the rest of the code calls
// satellite_state() (core/rtklib/satellite_states.hpp), which uses this.
//
// What is reproduced, as b34 does it:
// - Selection (teph = ephemeris_time): the record of the satellite whose toe is closest to
//   teph, within 7201 s (GPS, QZSS, IRNSS), 21601 s (BeiDou), 14400 s (Galileo), 1800 s
//   (GLONASS); on equal distance the later record in the navigation data. Galileo: only
//   records of the data source RTKLIB's getseleph(SYS_GAL) asks for (default I/NAV, code bit
//   9; F/NAV is bit 8) and only once their toe is strictly before teph (AOD > 0).
// - Position at t and at t + 1 ms; velocity and clock drift are the 1 ms differences.
// - Keplerian systems: per-system mu and earth rotation (GPS/QZSS/IRNSS IS-GPS values,
//   Galileo, BeiDou), Kepler's equation by Newton to 1e-13 (30 iterations at most),
//   BeiDou GEO (C01-C05, C59-C63) through the inclined frame rotated by -5 deg, clock
//   polynomial about toc with the relativistic correction -2 sqrt(mu A) e sin(E) / c^2,
//   variance from the URA index (GPS table, 6144 m beyond it) or the Galileo SISA index
//   (500 m for NAPA). A record with A <= 0 gives the all-zero state RTKLIB gives.
// - GLONASS: clock -taun + gamn (t - toe), orbit by RK4 steps of 60 s of the PZ-90 J2 model
//   with the broadcast luni-solar acceleration, variance (5 m)^2.
// - health_flags is the selected record's health word (satpos reports it as svh).
// Not reproduced: SBAS (nullopt here; satellite_state() asks RTKLIB for those), and a Kepler
// iteration that does not converge, where RTKLIB returns uninitialised values (nullopt here).
#include <optional>

#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/rtklib/satellite_states.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

// The state at `transmit_time` (GPST) from the ephemeris RTKLIB selects for `ephemeris_time`:
// the contract of satellite_state(). Takes rtklib_mutex() for the whole evaluation (it reads
// nav_t, which every other user reads and frees under that lock, and RTKLIB's Galileo
// selection setting); the caller must not hold it.
std::optional<SatelliteState> broadcast_satellite_state(const Navigation& navigation,
                                                        SatelliteId sat, Time transmit_time,
                                                        Time ephemeris_time);

}  // namespace livgo::rtk
