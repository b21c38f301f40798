#include "core/rtklib/satellite_states.hpp"

#include <algorithm>
#include <set>

#include "core/rtklib/broadcast_orbit.hpp"
#include "core/rtklib/rtklib_internal.hpp"

namespace livgo::rtk {

namespace {

// Caller holds the lock.
uint8_t code_locked(std::array<char, 2> code) {
  const char text[3] = {code[0], code[1], '\0'};
  return obs2code(text);
}

// Caller holds the lock. The first record of the satellite, as RTKLIB's gettgd reads it.
const eph_t* first_ephemeris(const nav_t& nav, int sat) {
  for (int i = 0; i < nav.n; ++i) {
    if (nav.eph[i].sat == sat) return &nav.eph[i];
  }
  return nullptr;
}
const geph_t* first_glonass_ephemeris(const nav_t& nav, int sat) {
  for (int i = 0; i < nav.ng; ++i) {
    if (nav.geph[i].sat == sat) return &nav.geph[i];
  }
  return nullptr;
}

}  // namespace

std::optional<SatelliteState> satellite_state(const Navigation& navigation, SatelliteId sat,
                                              Time transmit_time, Time ephemeris_time) {
  // SBAS orbits are not reproduced by broadcast_orbit.cpp; they are rare enough for satpos.
  if (sat.system == GnssSystem::sbas) {
    return rtklib_satellite_state(navigation, sat, transmit_time, ephemeris_time);
  }
  return broadcast_satellite_state(navigation, sat, transmit_time, ephemeris_time);
}

std::optional<SatelliteState> rtklib_satellite_state(const Navigation& navigation, SatelliteId sat,
                                                     Time transmit_time, Time ephemeris_time) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  const int number = satellite_number_locked(sat);
  if (number <= 0) return std::nullopt;
  double rs[6] = {0}, dts[2] = {0}, var = 0.0;
  int svh = 0;
  if (!satpos(to_rtklib(transmit_time), to_rtklib(ephemeris_time), number, EPHOPT_BRDC,
              &navigation.impl().nav, rs, dts, &var, &svh)) {
    return std::nullopt;
  }
  SatelliteState state;
  state.sat = sat;
  state.position_ecef = Eigen::Vector3d(rs[0], rs[1], rs[2]);
  state.velocity_ecef = Eigen::Vector3d(rs[3], rs[4], rs[5]);
  state.clock_bias_s = dts[0];
  state.clock_drift_sps = dts[1];
  state.variance_m2 = var;
  state.health_flags = svh;
  return state;
}

std::vector<SatelliteId> satellites_in(const Navigation& navigation) {
  const nav_t& nav = navigation.impl().nav;
  std::set<int> numbers;
  for (int i = 0; i < nav.n; ++i) numbers.insert(nav.eph[i].sat);
  for (int i = 0; i < nav.ng; ++i) numbers.insert(nav.geph[i].sat);
  std::vector<SatelliteId> out;
  for (int n : numbers) {
    if (auto id = satellite_id(n)) out.push_back(*id);
  }
  std::sort(out.begin(), out.end());
  return out;
}

double signal_frequency_hz(const Navigation& navigation, SatelliteId sat,
                           std::array<char, 2> code) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  const int number = satellite_number_locked(sat);
  const uint8_t c = code_locked(code);
  if (number <= 0 || c == CODE_NONE) return 0.0;
  return sat2freq(number, c, &navigation.impl().nav);
}

double satellite_code_bias_m(const Navigation& navigation, SatelliteId sat,
                             std::array<char, 2> code) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  const nav_t& nav = navigation.impl().nav;
  const int number = satellite_number_locked(sat);
  if (number <= 0) return 0.0;
  const char band = code[0];
  auto sq = [](double x) { return x * x; };
  if (sat.system == GnssSystem::glonass) {
    const geph_t* g = first_glonass_ephemeris(nav, number);
    if (!g) return 0.0;
    // pntpos: P1 - b1 / (gamma - 1) with b1 = -dtaun c; the G2 code holds gamma times that.
    const double gamma = sq(FREQ1_GLO / FREQ2_GLO);
    const double b1 = -g->dtaun * CLIGHT / (gamma - 1.0);
    return band == '2' ? gamma * b1 : band == '1' ? b1 : 0.0;
  }
  const eph_t* e = first_ephemeris(nav, number);
  if (!e) return 0.0;
  switch (sat.system) {
    case GnssSystem::gps:
    case GnssSystem::qzss:
      if (band == '1') return e->tgd[0] * CLIGHT;
      if (band == '2') return sq(FREQ1 / FREQ2) * e->tgd[0] * CLIGHT;
      if (band == '5') return sq(FREQ1 / FREQ5) * e->tgd[0] * CLIGHT;
      return 0.0;
    case GnssSystem::galileo:
      // I/NAV (RTKLIB's default selection): BGD(E1,E5b) in tgd[1].
      if (band == '1') return e->tgd[1] * CLIGHT;
      if (band == '7') return sq(FREQ1 / FREQ7) * e->tgd[1] * CLIGHT;
      if (band == '5') return sq(FREQ1 / FREQ5) * e->tgd[0] * CLIGHT;
      return 0.0;
    case GnssSystem::beidou:
      // Broadcast clock refers to B3I: TGD1 (B1/B3), TGD2 (B2/B3).
      if (band == '2') return e->tgd[0] * CLIGHT;
      if (band == '7') return e->tgd[1] * CLIGHT;
      return 0.0;
    default:
      return 0.0;
  }
}

double geometric_range_m(const Eigen::Vector3d& satellite_ecef,
                         const Eigen::Vector3d& receiver_ecef, Eigen::Vector3d* line_of_sight) {
  // Pure arithmetic, but through RTKLIB so the formula cannot drift from its geodist.
  double e[3] = {0.0, 0.0, 0.0};
  const double r = geodist(satellite_ecef.data(), receiver_ecef.data(), e);
  if (line_of_sight) *line_of_sight = Eigen::Vector3d(e[0], e[1], e[2]);
  return r;
}

}  // namespace livgo::rtk
