#include "core/rtklib/rinex_writer.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "core/rtklib/rtklib_internal.hpp"

namespace livgo::rtk {

namespace {

constexpr int kRinexVersion = 304;
constexpr const char* kProgram = "livgo";

// RTKLIB's per-system tables in rnxopt_t run G R E J S C I.
int table_index(GnssSystem system) {
  switch (system) {
    case GnssSystem::gps:
      return 0;
    case GnssSystem::glonass:
      return 1;
    case GnssSystem::galileo:
      return 2;
    case GnssSystem::qzss:
      return 3;
    case GnssSystem::sbas:
      return 4;
    case GnssSystem::beidou:
      return 5;
    case GnssSystem::irnss:
      return 6;
  }
  return 0;
}

void copy_text(char* dest, size_t size, const std::string& text) {
  std::snprintf(dest, size, "%s", text.c_str());
}

// fclose on every path; write errors surface through close().
class OutputFile {
 public:
  explicit OutputFile(const std::string& path) : path_(path), fp_(std::fopen(path.c_str(), "w")) {
    if (!fp_)
      throw InputError(path, std::string("cannot open for writing: ") + std::strerror(errno));
  }
  ~OutputFile() {
    if (fp_) std::fclose(fp_);
  }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  FILE* get() const { return fp_; }
  void check(int status, const char* what) const {
    if (!status || std::ferror(fp_)) throw InputError(path_, std::string("write failed: ") + what);
  }
  void close() {
    const bool failed = std::ferror(fp_) != 0;
    const int status = std::fclose(fp_);
    fp_ = nullptr;
    if (failed || status != 0) throw InputError(path_, "write failed");
  }

 private:
  std::string path_;
  FILE* fp_;
};

// nav_t for outrnxobsh's GLONASS SLOT / FRQ # line. RTKLIB indexes nav->geph by slot there
// (geph[prn-1]) whatever ng is, so geph must have MAXPRNGLO zeroed records.
struct HeaderNav {
  nav_t nav{};
  std::unique_ptr<geph_t[]> geph{new geph_t[MAXPRNGLO]()};
  HeaderNav() { nav.geph = geph.get(); }
};

// GLONASS channel k from a G1/G2 carrier frequency; nullopt for other bands.
std::optional<int> glonass_channel(std::array<char, 2> code, double frequency_hz) {
  if (!(frequency_hz > 0.0)) return std::nullopt;
  if (code[0] == '1') return static_cast<int>(std::lround((frequency_hz - FREQ1_GLO) / DFRQ1_GLO));
  if (code[0] == '2') return static_cast<int>(std::lround((frequency_hz - FREQ2_GLO) / DFRQ2_GLO));
  return std::nullopt;
}

struct TypesPresent {
  bool C = false, L = false, D = false, S = false;
};

double median_interval(const std::vector<GnssEpoch>& epochs) {
  std::vector<double> d;
  for (size_t i = 1; i < epochs.size(); ++i)
    d.push_back(diff_seconds(epochs[i].t, epochs[i - 1].t));
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return std::round(d[d.size() / 2] * 1000.0) / 1000.0;
}

// Caller holds the lock. One obsd_t per satellite; signals in the slot of their band
// (code2idx) or, when that is taken, in the first free extra slot.
std::vector<obsd_t> to_obsd(const std::string& path, const GnssEpoch& epoch) {
  std::map<int, obsd_t> by_sat;
  for (const auto& o : epoch.observations) {
    const int sys = rtklib_system(o.sat.system);
    const int sat = satellite_number_locked(o.sat);
    if (sat <= 0) throw InputError(path, "satellite " + o.sat.to_string() + " unknown to RTKLIB");
    const std::string code_text = o.code_string();
    const uint8_t code = obs2code(code_text.c_str());
    if (code == CODE_NONE) {
      throw InputError(path, "observation code '" + code_text + "' of " + o.sat.to_string() +
                                 " unknown to RTKLIB");
    }
    auto [it, inserted] = by_sat.try_emplace(sat);
    obsd_t& d = it->second;
    if (inserted) {
      d = obsd_t{};
      d.time = to_rtklib(epoch.t);
      d.sat = static_cast<uint8_t>(sat);
      d.rcv = 1;
    }
    int slot = code2idx(sys, code);
    if (slot < 0 || slot >= NFREQ || d.code[slot] != CODE_NONE) {
      slot = -1;
      for (int k = NFREQ; k < NFREQ + NEXOBS; ++k) {
        if (d.code[k] == CODE_NONE) {
          slot = k;
          break;
        }
      }
      if (slot < 0) {
        throw InputError(path, "too many signals for " + o.sat.to_string() + " at one epoch");
      }
    }
    d.code[slot] = code;
    // RTKLIB keeps a missing observable as 0.
    d.P[slot] = std::isfinite(o.pseudorange_m) ? o.pseudorange_m : 0.0;
    d.L[slot] = std::isfinite(o.carrier_phase_cycles) ? o.carrier_phase_cycles : 0.0;
    d.D[slot] = std::isfinite(o.doppler_hz) ? static_cast<float>(o.doppler_hz) : 0.0f;
    d.SNR[slot] =
        std::isfinite(o.cn0_dbhz)
            ? static_cast<uint16_t>(std::clamp(std::lround(o.cn0_dbhz / SNR_UNIT), 0L, 65535L))
            : 0;
    d.LLI[slot] = o.lli & (kLliSlip | kLliHalfCycle);
  }
  std::vector<obsd_t> out;
  out.reserve(by_sat.size());
  for (auto& [sat, d] : by_sat) out.push_back(d);
  return out;
}

}  // namespace

void write_rinex_obs(const std::string& path, const ObservationFile& file) {
  const auto& epochs = file.epochs;
  if (epochs.empty()) throw InputError(path, "no observation epochs to write");

  // Observation types per system, in band then code order, C L D S per code.
  std::map<GnssSystem, std::map<std::array<char, 2>, TypesPresent>> types;
  std::map<int, int> glonass_channels;  // slot -> k
  for (const auto& epoch : epochs) {
    for (const auto& o : epoch.observations) {
      TypesPresent& t = types[o.sat.system][o.code];
      t.C |= std::isfinite(o.pseudorange_m);
      t.L |= std::isfinite(o.carrier_phase_cycles);
      t.D |= std::isfinite(o.doppler_hz);
      t.S |= std::isfinite(o.cn0_dbhz);
      if (o.sat.system == GnssSystem::glonass) {
        if (auto k = glonass_channel(o.code, o.frequency_hz)) glonass_channels[o.sat.prn] = *k;
      }
    }
  }

  rnxopt_t opt{};
  opt.rnxver = kRinexVersion;
  for (auto& mask : opt.mask) std::memset(mask, '1', sizeof(mask));
  copy_text(opt.prog, sizeof(opt.prog), kProgram);
  copy_text(opt.runby, sizeof(opt.runby), kProgram);
  copy_text(opt.marker, sizeof(opt.marker), file.station.marker_name);
  copy_text(opt.rec[1], sizeof(opt.rec[1]), file.station.receiver_type);
  copy_text(opt.ant[1], sizeof(opt.ant[1]), file.station.antenna_type);
  for (int i = 0; i < 3; ++i) opt.apppos[i] = file.station.approx_position_ecef[i];
  // Header order is height/east/north; StationInfo (RTKLIB sta_t.del) is east/north/up.
  opt.antdel[0] = file.station.antenna_delta[2];
  opt.antdel[1] = file.station.antenna_delta[0];
  opt.antdel[2] = file.station.antenna_delta[1];
  opt.tint = median_interval(epochs);
  opt.tstart = to_rtklib(epochs.front().t);
  opt.tend = to_rtklib(epochs.back().t);
  for (const auto& [system, codes] : types) {
    opt.navsys |= rtklib_system(system);
    const int s = table_index(system);
    std::vector<std::array<char, 2>> ordered;
    for (const auto& [code, present] : codes) ordered.push_back(code);
    // Band order as RTKLIB indexes frequencies (L1 before L2 ...), then code letter.
    const int sys = rtklib_system(system);  // lambdas cannot capture bindings before C++20
    std::stable_sort(ordered.begin(), ordered.end(), [sys](const auto& a, const auto& b) {
      const std::string ta(a.begin(), a.end()), tb(b.begin(), b.end());
      std::lock_guard<std::mutex> guard(rtklib_mutex());
      return code2idx(sys, obs2code(ta.c_str())) < code2idx(sys, obs2code(tb.c_str()));
    });
    for (const auto& code : ordered) {
      const TypesPresent& present = codes.at(code);
      const std::pair<char, bool> kinds[] = {
          {'C', present.C}, {'L', present.L}, {'D', present.D}, {'S', present.S}};
      for (const auto& [letter, has] : kinds) {
        if (!has) continue;
        if (opt.nobs[s] >= MAXOBSTYPE) throw InputError(path, "too many observation types");
        std::snprintf(opt.tobs[s][opt.nobs[s]++], 4, "%c%c%c", letter, code[0], code[1]);
      }
    }
  }

  HeaderNav header_nav;
  for (const auto& [slot, k] : glonass_channels) {
    if (slot >= 1 && slot <= MAXPRNGLO && k >= -7 && k <= 6)
      header_nav.nav.glo_fcn[slot - 1] = k + 8;
  }

  OutputFile out(path);
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  out.check(outrnxobsh(out.get(), &opt, &header_nav.nav), "header");
  for (const auto& epoch : epochs) {
    std::vector<obsd_t> obs = to_obsd(path, epoch);
    if (obs.empty()) continue;
    if (obs.size() > MAXOBS) throw InputError(path, "more than 96 satellites in one epoch");
    out.check(outrnxobsb(out.get(), &opt, obs.data(), static_cast<int>(obs.size()), 0), "epoch");
  }
  out.close();
}

void write_rinex_nav(const std::string& path, const Navigation& navigation) {
  const nav_t& nav = navigation.impl().nav;
  rnxopt_t opt{};
  opt.rnxver = kRinexVersion;
  opt.navsys = SYS_GPS | SYS_GLO | SYS_GAL | SYS_QZS | SYS_CMP | SYS_IRN;
  opt.outiono = 1;
  copy_text(opt.prog, sizeof(opt.prog), kProgram);
  copy_text(opt.runby, sizeof(opt.runby), kProgram);

  // Records grouped by satellite, then in time: easier to read, and RTKLIB's reader sorts
  // anyway.
  std::vector<const eph_t*> kepler;
  for (int i = 0; i < nav.n; ++i) kepler.push_back(&nav.eph[i]);
  std::stable_sort(kepler.begin(), kepler.end(), [](const eph_t* a, const eph_t* b) {
    return a->sat != b->sat ? a->sat < b->sat : timediff(a->toe, b->toe) < 0.0;
  });
  std::vector<const geph_t*> glonass;
  for (int i = 0; i < nav.ng; ++i) glonass.push_back(&nav.geph[i]);
  std::stable_sort(glonass.begin(), glonass.end(), [](const geph_t* a, const geph_t* b) {
    return a->sat != b->sat ? a->sat < b->sat : timediff(a->toe, b->toe) < 0.0;
  });

  OutputFile out(path);
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  out.check(outrnxnavh(out.get(), &opt, &nav), "header");
  for (const eph_t* e : kepler) out.check(outrnxnavb(out.get(), &opt, e), "ephemeris");
  for (const geph_t* g : glonass) out.check(outrnxgnavb(out.get(), &opt, g), "GLONASS ephemeris");
  out.close();
}

}  // namespace livgo::rtk
