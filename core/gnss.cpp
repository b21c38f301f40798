#include "core/gnss.hpp"

#include <cctype>
#include <cmath>
#include <limits>

namespace livgo {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

std::optional<ClockSystem> clock_system_of(GnssSystem system) {
  switch (system) {
    case GnssSystem::gps:
    case GnssSystem::qzss: return ClockSystem::gps;
    case GnssSystem::beidou: return ClockSystem::beidou;
    case GnssSystem::galileo: return ClockSystem::galileo;
    case GnssSystem::glonass: return ClockSystem::glonass;
    case GnssSystem::sbas:
    case GnssSystem::irnss: return std::nullopt;
  }
  return std::nullopt;
}

char system_letter(GnssSystem system) {
  switch (system) {
    case GnssSystem::gps: return 'G';
    case GnssSystem::glonass: return 'R';
    case GnssSystem::galileo: return 'E';
    case GnssSystem::beidou: return 'C';
    case GnssSystem::qzss: return 'J';
    case GnssSystem::sbas: return 'S';
    case GnssSystem::irnss: return 'I';
  }
  return '?';
}

std::optional<GnssSystem> system_from_letter(char letter) {
  switch (std::toupper(static_cast<unsigned char>(letter))) {
    case 'G': return GnssSystem::gps;
    case 'R': return GnssSystem::glonass;
    case 'E': return GnssSystem::galileo;
    case 'C': return GnssSystem::beidou;
    case 'J': return GnssSystem::qzss;
    case 'S': return GnssSystem::sbas;
    case 'I': return GnssSystem::irnss;
    default: return std::nullopt;
  }
}

std::string SatelliteId::to_string() const {
  const int number = prn;
  std::string out(1, system_letter(system));
  if (number < 10) out += '0';
  out += std::to_string(number);
  return out;
}

std::optional<SatelliteId> SatelliteId::parse(const std::string& text) {
  if (text.size() < 2 || text.size() > 4) return std::nullopt;
  const auto system = system_from_letter(text[0]);
  if (!system) return std::nullopt;
  int number = 0;
  for (size_t i = 1; i < text.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return std::nullopt;
    number = number * 10 + (text[i] - '0');
  }
  if (number <= 0 || number > 99) return std::nullopt;
  return SatelliteId{*system, static_cast<std::uint8_t>(number)};
}

GnssObservation::GnssObservation()
    : pseudorange_m(kNaN),
      carrier_phase_cycles(kNaN),
      doppler_hz(kNaN),
      cn0_dbhz(kNaN),
      pseudorange_std_m(kNaN),
      carrier_phase_std_cycles(kNaN),
      doppler_std_hz(kNaN),
      ionosphere_l1_m(kNaN),
      ionosphere_l1_std_m(kNaN) {}

double GnssObservation::wavelength_m() const {
  return frequency_hz > 0.0 ? kSpeedOfLight / frequency_hz : kNaN;
}

}  // namespace livgo
