#pragma once
// Raw GNSS observations as the receiver reports them, independent of RTKLIB.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/time.hpp"

namespace livgo {

enum class GnssSystem : std::uint8_t { gps, glonass, galileo, beidou, qzss, sbas, irnss };

// The receiver clock states of the estimator: one bias per system it can fuse. QZSS is
// aligned to GPS time and shares the GPS clock; SBAS/IRNSS are not fused.
enum class ClockSystem : std::uint8_t { gps = 0, beidou = 1, galileo = 2, glonass = 3 };
constexpr int kNumClockSystems = 4;
std::optional<ClockSystem> clock_system_of(GnssSystem system);

// RINEX 3 system letter: G R E C J S I.
char system_letter(GnssSystem system);
std::optional<GnssSystem> system_from_letter(char letter);

struct SatelliteId {
  GnssSystem system = GnssSystem::gps;
  // The satellite number as RINEX writes it: G01 -> 1, J01 -> 1 (QZSS PRN 193), S20 -> 20
  // (SBAS PRN 120). The RTKLIB adapter maps the offsets.
  std::uint8_t prn = 0;

  std::string to_string() const;  // "G05", "E11", "S20", "J01"
  // Parses "G05", "R7", "E11" ... ; nullopt when malformed.
  static std::optional<SatelliteId> parse(const std::string& text);
  friend bool operator==(SatelliteId a, SatelliteId b) {
    return a.system == b.system && a.prn == b.prn;
  }
  friend bool operator!=(SatelliteId a, SatelliteId b) { return !(a == b); }
  friend bool operator<(SatelliteId a, SatelliteId b) {
    return a.system != b.system ? a.system < b.system : a.prn < b.prn;
  }
};

// Loss-of-lock indicator bits (RINEX): 1 = lost lock / possible cycle slip, 2 = half-cycle
// ambiguity.
constexpr std::uint8_t kLliSlip = 0x01;
constexpr std::uint8_t kLliHalfCycle = 0x02;

// One signal of one satellite at one epoch. Missing observables are NaN (not zero: a zero
// Doppler is a real measurement of a satellite at the zenith of a static receiver).
struct GnssObservation {
  SatelliteId sat;
  std::array<char, 2> code{{'1', 'C'}};  // RINEX 3 observation code without the type letter
  double frequency_hz = 0.0;              // carrier frequency (GLONASS FDMA: per channel)
  double pseudorange_m;
  double carrier_phase_cycles;
  double doppler_hz;  // RINEX/RTKLIB sign: positive when approaching (range rate = -lambda*D)
  double cn0_dbhz;
  std::uint8_t lli = 0;
  // Receiver-reported standard deviations (u-blox RAWX); NaN when unknown.
  double pseudorange_std_m;
  double carrier_phase_std_cycles;
  double doppler_std_hz;
  // Not measured: the satellite's slant ionospheric delay referred to GPS L1 (scale by
  // (f_L1/f)^2) and its sigma, m, where a second frequency's carrier levelled it
  // (estimator/gnss/ionosphere_leveller.hpp); NaN otherwise.
  double ionosphere_l1_m;
  double ionosphere_l1_std_m;

  GnssObservation();
  std::string code_string() const { return std::string(code.begin(), code.end()); }
  double wavelength_m() const;  // NaN when the frequency is unknown
};

struct GnssEpoch {
  Time t;  // receiver time tag, GPS time scale
  std::vector<GnssObservation> observations;
};

// Speed of light, m/s, as GNSS ICDs define it.
constexpr double kSpeedOfLight = 299792458.0;

}  // namespace livgo
