#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/error.hpp"
#include "core/rtklib/rtklib_internal.hpp"

// RTKLIB calls these back; the library leaves them to the application. Messages go to the
// debug log, never to the terminal.
extern "C" int showmsg(const char* format, ...) {
  if (!spdlog::should_log(spdlog::level::trace)) return 0;
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  if (buffer[0] != '\0') spdlog::trace("rtklib: {}", buffer);
  return 0;
}
extern "C" void settspan(gtime_t, gtime_t) {}
extern "C" void settime(gtime_t) {}

namespace livgo::rtk {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// RTKLIB's RINEX reader expands '*' wildcards and decompresses .gz/.Z/.zip/.tar files by
// running gzip/tar through system() with the file name: with uploaded names that is a shell
// injection. We only hand it plain, existing files.
void check_plain_readable_file(const std::string& path) {
  static const char* const kCompressed[] = {".gz", ".Z", ".zip", ".tar", ".bz2", ".tgz", ".z"};
  if (path.find_first_of("*?") != std::string::npos) {
    throw InputError(path, "wildcards are not accepted in GNSS file names");
  }
  for (const char* ext : kCompressed) {
    const size_t n = std::strlen(ext);
    if (path.size() > n && path.compare(path.size() - n, n, ext) == 0) {
      throw InputError(path, "compressed RINEX is not read directly: decompress it first");
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  char c;
  if (!in.get(c)) throw InputError(path, "file is empty");
}

std::string trimmed(const char* text, size_t max_len) {
  std::string s(text, strnlen(text, max_len));
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// Caller holds the lock.
std::vector<GnssObservation> convert_observations(const obsd_t& o, const nav_t* nav) {
  std::vector<GnssObservation> out;
  int prn = 0;
  const int sys = satsys(o.sat, &prn);
  if (sys == SYS_NONE) return out;
  const auto id = satellite_from_rtklib(sys, prn);
  if (!id) return out;
  const SatelliteId sat = *id;
  for (int f = 0; f < NFREQ + NEXOBS; ++f) {
    if (o.code[f] == CODE_NONE) continue;
    GnssObservation obs;
    obs.sat = sat;
    const char* code = code2obs(o.code[f]);
    if (code && std::strlen(code) >= 2) obs.code = {code[0], code[1]};
    obs.frequency_hz = nav ? sat2freq(o.sat, o.code[f], nav) : 0.0;
    if (obs.frequency_hz <= 0.0 && sys != SYS_GLO) obs.frequency_hz = code2freq(sys, o.code[f], 0);
    // RTKLIB stores a missing observable as 0.
    obs.pseudorange_m = o.P[f] != 0.0 ? o.P[f] : kNaN;
    obs.carrier_phase_cycles = o.L[f] != 0.0 ? o.L[f] : kNaN;
    obs.doppler_hz = o.D[f] != 0.0f ? static_cast<double>(o.D[f]) : kNaN;
    obs.cn0_dbhz = o.SNR[f] != 0 ? o.SNR[f] * SNR_UNIT : kNaN;
    obs.lli = o.LLI[f];
    out.push_back(obs);
  }
  return out;
}

}  // namespace

std::mutex& rtklib_mutex() {
  static std::mutex mutex;
  return mutex;
}

StructSizes struct_sizes() { return {sizeof(obsd_t), sizeof(prcopt_t), MAXSAT}; }

std::string library_version() { return std::string(VER_RTKLIB) + " " + PATCH_LEVEL; }

GTime to_gtime(Time t) {
  GTime g;
  t.to_gpst_unix(g.time, g.sec);
  return g;
}

Time from_gtime(GTime g) { return Time::from_gpst_unix(g.time, g.sec); }

gtime_t to_rtklib(Time t) {
  const GTime g = to_gtime(t);
  gtime_t out;
  out.time = static_cast<time_t>(g.time);
  out.sec = g.sec;
  return out;
}

Time from_rtklib(gtime_t g) { return from_gtime(GTime{static_cast<std::int64_t>(g.time), g.sec}); }

int rtklib_system(GnssSystem system) {
  switch (system) {
    case GnssSystem::gps: return SYS_GPS;
    case GnssSystem::glonass: return SYS_GLO;
    case GnssSystem::galileo: return SYS_GAL;
    case GnssSystem::beidou: return SYS_CMP;
    case GnssSystem::qzss: return SYS_QZS;
    case GnssSystem::sbas: return SYS_SBS;
    case GnssSystem::irnss: return SYS_IRN;
  }
  return SYS_NONE;
}

std::optional<SatelliteId> satellite_from_rtklib(int sys, int rtklib_prn) {
  GnssSystem system;
  int offset = 0;
  switch (sys) {
    case SYS_GPS: system = GnssSystem::gps; break;
    case SYS_GLO: system = GnssSystem::glonass; break;
    case SYS_GAL: system = GnssSystem::galileo; break;
    case SYS_CMP: system = GnssSystem::beidou; break;
    case SYS_QZS: system = GnssSystem::qzss, offset = 192; break;
    case SYS_SBS: system = GnssSystem::sbas, offset = 100; break;
    case SYS_IRN: system = GnssSystem::irnss; break;
    default: return std::nullopt;
  }
  return SatelliteId{system, static_cast<std::uint8_t>(rtklib_prn - offset)};
}

int satellite_number_locked(SatelliteId id) {
  const int offset = id.system == GnssSystem::sbas ? 100 : id.system == GnssSystem::qzss ? 192 : 0;
  return satno(rtklib_system(id.system), id.prn + offset);
}

std::optional<SatelliteId> satellite_id_locked(int number) {
  int prn = 0;
  const int sys = satsys(number, &prn);
  return satellite_from_rtklib(sys, prn);
}

int satellite_number(SatelliteId id) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  return satellite_number_locked(id);
}

std::optional<SatelliteId> satellite_id(int number) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  return satellite_id_locked(number);
}

// ---- Navigation ----

Navigation::Impl::~Impl() {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  freenav(&nav, 0xFF);
}

Navigation::Navigation() : impl_(std::make_unique<Impl>()) {}
Navigation::~Navigation() = default;
Navigation::Navigation(Navigation&&) noexcept = default;
Navigation& Navigation::operator=(Navigation&&) noexcept = default;

std::size_t Navigation::num_ephemerides() const {
  return static_cast<std::size_t>(impl_->nav.n);
}
std::size_t Navigation::num_glonass_ephemerides() const {
  return static_cast<std::size_t>(impl_->nav.ng);
}

std::optional<int> Navigation::glonass_channel(int prn) const {
  for (int i = 0; i < impl_->nav.ng; ++i) {
    int p = 0;
    std::lock_guard<std::mutex> guard(rtklib_mutex());
    if (satsys(impl_->nav.geph[i].sat, &p) == SYS_GLO && p == prn) return impl_->nav.geph[i].frq;
  }
  return std::nullopt;
}

Navigation read_rinex_nav(const std::vector<std::string>& paths) {
  Navigation navigation;
  nav_t& nav = navigation.impl().nav;
  for (const auto& path : paths) {
    check_plain_readable_file(path);
    std::lock_guard<std::mutex> guard(rtklib_mutex());
    const int before = nav.n + nav.ng + nav.ns;
    const int status = readrnx(path.c_str(), 1, "", nullptr, &nav, nullptr);
    if (status <= 0 || nav.n + nav.ng + nav.ns == before) {
      throw InputError(path, "no broadcast ephemeris found (not a RINEX navigation file?)");
    }
  }
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  uniqnav(&nav);  // sorts and removes duplicates (GLONASS channels come from the records)
  return navigation;
}

ObservationFile read_rinex_obs(const std::string& path, const Navigation* navigation) {
  check_plain_readable_file(path);
  ObservationFile file;
  obs_t obs{};
  sta_t sta{};
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  const int status = readrnx(path.c_str(), 1, "", &obs, nullptr, &sta);
  if (status <= 0 || obs.n == 0) {
    free(obs.data);
    throw InputError(path, "no observation epochs found (not a RINEX observation file?)");
  }
  const int num_epochs = sortobs(&obs);  // sorts by time, receiver, satellite; drops duplicates
  const nav_t* nav = navigation ? &navigation->impl().nav : nullptr;

  file.epochs.reserve(static_cast<size_t>(num_epochs));
  for (int i = 0; i < obs.n;) {
    GnssEpoch epoch;
    epoch.t = from_rtklib(obs.data[i].time);
    int j = i;
    for (; j < obs.n && timediff(obs.data[j].time, obs.data[i].time) == 0.0; ++j) {
      auto converted = convert_observations(obs.data[j], nav);
      epoch.observations.insert(epoch.observations.end(), converted.begin(), converted.end());
    }
    file.epochs.push_back(std::move(epoch));
    i = j;
  }
  free(obs.data);

  file.station.marker_name = trimmed(sta.name, sizeof(sta.name));
  file.station.receiver_type = trimmed(sta.rectype, sizeof(sta.rectype));
  file.station.antenna_type = trimmed(sta.antdes, sizeof(sta.antdes));
  file.station.approx_position_ecef = Eigen::Vector3d(sta.pos[0], sta.pos[1], sta.pos[2]);
  file.station.antenna_delta = Eigen::Vector3d(sta.del[0], sta.del[1], sta.del[2]);
  return file;
}

}  // namespace livgo::rtk
