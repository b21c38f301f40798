#include "core/rtklib/ubx_decoder.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "core/rtklib/navigation.hpp"
#include "core/rtklib/rtklib_internal.hpp"

namespace livgo::rtk {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Caller holds the lock. As rtklib_adapter.cpp converts RINEX observations.
void append_observations(const obsd_t& o, const nav_t& nav, std::vector<GnssObservation>& out) {
  int prn = 0;
  const int sys = satsys(o.sat, &prn);
  const std::optional<SatelliteId> sat = satellite_from_rtklib(sys, prn);
  if (!sat) return;
  for (int f = 0; f < NFREQ + NEXOBS; ++f) {
    if (o.code[f] == CODE_NONE) continue;
    GnssObservation obs;
    obs.sat = *sat;
    const char* code = code2obs(o.code[f]);
    if (code && std::strlen(code) >= 2) obs.code = {code[0], code[1]};
    obs.frequency_hz = sat2freq(o.sat, o.code[f], &nav);
    if (obs.frequency_hz <= 0.0 && sys != SYS_GLO) obs.frequency_hz = code2freq(sys, o.code[f], 0);
    // RTKLIB stores a missing observable as 0.
    obs.pseudorange_m = o.P[f] != 0.0 ? o.P[f] : kNaN;
    obs.carrier_phase_cycles = o.L[f] != 0.0 ? o.L[f] : kNaN;
    obs.doppler_hz = o.D[f] != 0.0f ? static_cast<double>(o.D[f]) : kNaN;
    obs.cn0_dbhz = o.SNR[f] != 0 ? o.SNR[f] * SNR_UNIT : kNaN;
    obs.lli = o.LLI[f];
    out.push_back(obs);
  }
}

}  // namespace

struct UbxDecoder::Impl {
  FILE* file = nullptr;
  raw_t* raw = nullptr;

  ~Impl() {
    std::lock_guard<std::mutex> guard(rtklib_mutex());
    if (raw) {
      free_raw(raw);
      std::free(raw);
    }
    if (file) std::fclose(file);
  }
};

UbxDecoder::UbxDecoder(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->file = std::fopen(path.c_str(), "rb");
  if (!impl_->file) throw InputError(path, "cannot open file");
  impl_->raw = static_cast<raw_t*>(std::calloc(1, sizeof(raw_t)));
  if (!impl_->raw) throw Error(path + ": out of memory for the UBX decoder");
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  if (!init_raw(impl_->raw, STRFMT_UBX)) {
    std::free(impl_->raw);
    impl_->raw = nullptr;
    throw Error(path + ": RTKLIB cannot initialise its UBX decoder");
  }
}

UbxDecoder::~UbxDecoder() = default;

std::uint64_t UbxDecoder::offset() const {
  const long pos = std::ftell(impl_->file);
  return pos < 0 ? 0 : static_cast<std::uint64_t>(pos);
}

std::optional<UbxItem> UbxDecoder::next() {
  for (;;) {
    UbxItem item;
    Navigation single;  // one record, converted by navigation.cpp after the lock is released
    {
      std::lock_guard<std::mutex> guard(rtklib_mutex());
      raw_t& raw = *impl_->raw;
      const int status = input_rawf(&raw, STRFMT_UBX, impl_->file);
      if (status == -2) return std::nullopt;  // end of file
      if (status == -1) {
        ++errors_;
        continue;
      }
      if (status == 1) {
        if (raw.obs.n <= 0) continue;
        item.kind = UbxItem::Kind::epoch;
        item.epoch.t = from_rtklib(raw.obs.data[0].time);
        for (int i = 0; i < raw.obs.n; ++i) {
          append_observations(raw.obs.data[i], raw.nav, item.epoch.observations);
        }
        if (item.epoch.observations.empty()) continue;
        return item;
      }
      if (status == 9) {
        item.kind = UbxItem::Kind::iono;
        for (int i = 0; i < 4; ++i) {
          item.iono.alpha[i] = raw.nav.ion_gps[i];
          item.iono.beta[i] = raw.nav.ion_gps[i + 4];
        }
        return item;
      }
      if (status != 2 || raw.ephsat <= 0) continue;
      int prn = 0;
      const int sys = satsys(raw.ephsat, &prn);
      nav_t& nav = single.impl().nav;
      if (sys == SYS_GLO) {
        nav.geph = static_cast<geph_t*>(std::calloc(1, sizeof(geph_t)));
        if (!nav.geph) continue;
        nav.geph[0] = raw.nav.geph[prn - 1];
        nav.ng = nav.ngmax = 1;
        item.kind = UbxItem::Kind::glonass_ephemeris;
      } else {
        nav.eph = static_cast<eph_t*>(std::calloc(1, sizeof(eph_t)));
        if (!nav.eph) continue;
        nav.eph[0] = raw.nav.eph[raw.ephsat - 1 + MAXSAT * raw.ephset];
        nav.n = nav.nmax = 1;
        item.kind = UbxItem::Kind::ephemeris;
      }
    }
    if (item.kind == UbxItem::Kind::glonass_ephemeris) {
      auto records = glonass_ephemerides(single);
      if (records.empty()) continue;
      item.glonass_ephemeris = records.front();
    } else {
      auto records = kepler_ephemerides(single);
      if (records.empty()) continue;
      item.ephemeris = records.front();
    }
    return item;
  }
}

}  // namespace livgo::rtk
