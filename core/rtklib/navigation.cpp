#include "core/rtklib/navigation.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/rtklib/rtklib_internal.hpp"

namespace livgo::rtk {

namespace {

// Caller holds the lock.
SatelliteId satellite_of(int sat) {
  const auto id = satellite_id_locked(sat);
  if (!id) throw Error("navigation: RTKLIB satellite number " + std::to_string(sat) + " has no name");
  return *id;
}

// Caller holds the lock.
int number_of(SatelliteId id) {
  const int n = satellite_number_locked(id);
  if (n <= 0) throw Error("navigation: satellite " + id.to_string() + " has no RTKLIB number");
  return n;
}

// Caller holds the lock.
WeekTow week_tow_locked(GnssSystem system, Time gpst) {
  WeekTow out{0, 0.0};
  if (system == GnssSystem::beidou) {
    out.tow = time2bdt(gpst2bdt(to_rtklib(gpst)), &out.week);
  } else {
    out.tow = time2gpst(to_rtklib(gpst), &out.week);
  }
  return out;
}

}  // namespace

WeekTow ephemeris_week_tow(GnssSystem system, Time gpst) {
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  return week_tow_locked(system, gpst);
}

double rinex_nav_value(double value, int significant_digits) {
  // The same arithmetic as RTKLIB's outnavf_n, then what its str2num does with the text.
  const double e = std::fabs(value) < 1e-99 ? 0.0 : std::floor(std::log10(std::fabs(value)) + 1.0);
  char digits[64];
  std::snprintf(digits, sizeof(digits), "%0*.0f", significant_digits,
                std::fabs(value) / std::pow(10.0, e - significant_digits));
  char text[80];
  if (static_cast<int>(std::strlen(digits)) > significant_digits) {
    // The mantissa rounded up to 10^n: RTKLIB would print one digit too many and shift every
    // following column (its reader then sees value / 10). The value that writes cleanly is 10^e.
    std::snprintf(text, sizeof(text), "%s0.1E%+03.0f", value < 0.0 ? "-" : "", e + 1.0);
  } else {
    std::snprintf(text, sizeof(text), "%s0.%sE%+03.0f", value < 0.0 ? "-" : "", digits, e);
  }
  return std::strtod(text, nullptr);
}

Navigation make_navigation(const std::vector<KeplerEphemeris>& kepler,
                           const std::vector<GlonassEphemeris>& glonass,
                           const KlobucharParameters& klobuchar) {
  Navigation navigation;
  nav_t& nav = navigation.impl().nav;
  std::lock_guard<std::mutex> guard(rtklib_mutex());

  // freenav() releases these with free().
  if (!kepler.empty()) {
    nav.eph = static_cast<eph_t*>(std::calloc(kepler.size(), sizeof(eph_t)));
    if (!nav.eph) throw Error("navigation: out of memory");
    nav.nmax = static_cast<int>(kepler.size());
  }
  for (const auto& k : kepler) {
    if (k.sat.system == GnssSystem::glonass || k.sat.system == GnssSystem::sbas) {
      throw Error("navigation: " + k.sat.to_string() + " has no Keplerian broadcast ephemeris");
    }
    eph_t& e = nav.eph[nav.n++];
    e.sat = number_of(k.sat);
    e.iode = k.iode;
    e.iodc = k.iodc;
    e.sva = k.ura;
    e.svh = k.health;
    const WeekTow wt = week_tow_locked(k.sat.system, k.toe);
    e.week = wt.week;
    e.toes = wt.tow;
    e.code = k.code;
    e.flag = 0;
    e.toe = to_rtklib(k.toe);
    e.toc = to_rtklib(k.toc);
    e.ttr = to_rtklib(k.ttr);
    e.A = k.A;
    e.e = k.e;
    e.i0 = k.i0;
    e.OMG0 = k.OMG0;
    e.omg = k.omg;
    e.M0 = k.M0;
    e.deln = k.delta_n;
    e.OMGd = k.OMG_dot;
    e.idot = k.i_dot;
    e.crc = k.crc;
    e.crs = k.crs;
    e.cuc = k.cuc;
    e.cus = k.cus;
    e.cic = k.cic;
    e.cis = k.cis;
    e.fit = k.fit_hours;
    e.f0 = k.af0;
    e.f1 = k.af1;
    e.f2 = k.af2;
    e.tgd[0] = k.tgd0;
    e.tgd[1] = k.tgd1;
  }

  if (!glonass.empty()) {
    nav.geph = static_cast<geph_t*>(std::calloc(glonass.size(), sizeof(geph_t)));
    if (!nav.geph) throw Error("navigation: out of memory");
    nav.ngmax = static_cast<int>(glonass.size());
  }
  for (const auto& g : glonass) {
    if (g.sat.system != GnssSystem::glonass) {
      throw Error("navigation: " + g.sat.to_string() + " is not a GLONASS satellite");
    }
    if (g.frequency_channel < -7 || g.frequency_channel > 6) {
      throw Error("navigation: " + g.sat.to_string() + " frequency channel " +
                  std::to_string(g.frequency_channel) + " outside [-7, 6]");
    }
    geph_t& e = nav.geph[nav.ng++];
    e.sat = number_of(g.sat);
    e.iode = g.iode;
    e.frq = g.frequency_channel;
    e.svh = g.health;
    e.sva = g.ura;
    e.age = g.age;
    e.toe = to_rtklib(g.toe);
    e.tof = to_rtklib(g.tof);
    for (int i = 0; i < 3; ++i) {
      e.pos[i] = g.position[i];
      e.vel[i] = g.velocity[i];
      e.acc[i] = g.acceleration[i];
    }
    e.taun = g.tau_n;
    e.gamn = g.gamma;
    e.dtaun = g.delta_tau_n;
    // The channel table that sat2freq and the RINEX obs header fall back on (FCN + 8).
    nav.glo_fcn[g.sat.prn - 1] = g.frequency_channel + 8;
  }

  for (int i = 0; i < 4; ++i) {
    nav.ion_gps[i] = klobuchar.alpha[i];
    nav.ion_gps[4 + i] = klobuchar.beta[i];
  }
  uniqnav(&nav);
  return navigation;
}

std::vector<KeplerEphemeris> kepler_ephemerides(const Navigation& navigation) {
  const nav_t& nav = navigation.impl().nav;
  std::vector<KeplerEphemeris> out;
  out.reserve(static_cast<size_t>(nav.n));
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  for (int i = 0; i < nav.n; ++i) {
    const eph_t& e = nav.eph[i];
    KeplerEphemeris k;
    k.sat = satellite_of(e.sat);
    k.toe = from_rtklib(e.toe);
    k.toc = from_rtklib(e.toc);
    k.ttr = from_rtklib(e.ttr);
    k.week = e.week;
    k.toe_tow = e.toes;
    k.iode = e.iode;
    k.iodc = e.iodc;
    k.health = e.svh;
    k.code = e.code;
    k.ura = e.sva;
    k.A = e.A;
    k.e = e.e;
    k.i0 = e.i0;
    k.omg = e.omg;
    k.OMG0 = e.OMG0;
    k.M0 = e.M0;
    k.delta_n = e.deln;
    k.OMG_dot = e.OMGd;
    k.i_dot = e.idot;
    k.cuc = e.cuc;
    k.cus = e.cus;
    k.crc = e.crc;
    k.crs = e.crs;
    k.cic = e.cic;
    k.cis = e.cis;
    k.af0 = e.f0;
    k.af1 = e.f1;
    k.af2 = e.f2;
    k.tgd0 = e.tgd[0];
    k.tgd1 = e.tgd[1];
    k.fit_hours = e.fit;
    out.push_back(k);
  }
  return out;
}

std::vector<GlonassEphemeris> glonass_ephemerides(const Navigation& navigation) {
  const nav_t& nav = navigation.impl().nav;
  std::vector<GlonassEphemeris> out;
  out.reserve(static_cast<size_t>(nav.ng));
  std::lock_guard<std::mutex> guard(rtklib_mutex());
  for (int i = 0; i < nav.ng; ++i) {
    const geph_t& e = nav.geph[i];
    GlonassEphemeris g;
    g.sat = satellite_of(e.sat);
    g.toe = from_rtklib(e.toe);
    g.tof = from_rtklib(e.tof);
    g.frequency_channel = e.frq;
    g.iode = e.iode;
    g.health = e.svh;
    g.age = e.age;
    g.ura = e.sva;
    g.position = Eigen::Vector3d(e.pos[0], e.pos[1], e.pos[2]);
    g.velocity = Eigen::Vector3d(e.vel[0], e.vel[1], e.vel[2]);
    g.acceleration = Eigen::Vector3d(e.acc[0], e.acc[1], e.acc[2]);
    g.tau_n = e.taun;
    g.gamma = e.gamn;
    g.delta_tau_n = e.dtaun;
    out.push_back(g);
  }
  return out;
}

KlobucharParameters klobuchar_parameters(const Navigation& navigation) {
  const nav_t& nav = navigation.impl().nav;
  KlobucharParameters k;
  for (int i = 0; i < 4; ++i) {
    k.alpha[i] = nav.ion_gps[i];
    k.beta[i] = nav.ion_gps[4 + i];
  }
  return k;
}

}  // namespace livgo::rtk
