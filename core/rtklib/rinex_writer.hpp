#pragma once
// RINEX 3.04 writers through RTKLIB's own (outrnxobsh/outrnxobsb, outrnxnavh/outrnxnavb/
// outrnxgnavb), so what read_rinex_obs / read_rinex_nav and rnx2rtkp read back is what RTKLIB
// itself would have written. Precision of the formats: pseudorange, phase, Doppler and C/N0
// 0.001 (m, cycles, Hz, dB-Hz; RTKLIB keeps Doppler as float), navigation fields 12
// significant digits (see rinex_nav_value), ionosphere header parameters 4.
#include <string>

#include "core/rtklib/rtklib_adapter.hpp"

namespace livgo::rtk {

// A mixed observation file of `file.epochs` (all systems and signals present), with the
// header's marker, receiver and antenna types, approximate position and antenna delta
// (StationInfo::antenna_delta is east/north/up, as read_rinex_obs fills it), the observation
// types that occur (C/L/D/S per signal, a type only when some epoch has a value), the interval
// (median epoch spacing) and the GLONASS slots/channels derived from the observations'
// frequencies. Missing observables (NaN) are left blank, LLI bits 0-1 are written on phase.
// Throws InputError naming `path` when it cannot be written or an observation code is not
// one RTKLIB knows.
void write_rinex_obs(const std::string& path, const ObservationFile& file);

// A mixed navigation file of every ephemeris in `navigation` (GPS, Galileo, BeiDou, QZSS and
// GLONASS records) with the GPS Klobuchar parameters in the header. Throws InputError naming
// `path` when it cannot be written.
void write_rinex_nav(const std::string& path, const Navigation& navigation);

}  // namespace livgo::rtk
