// Our evaluation of broadcast ephemerides (core/rtklib/broadcast_orbit.cpp) against RTKLIB's
// satpos(EPHOPT_BRDC) itself, satellite by satellite, at many times: inside the validity of
// the records, on the selection boundaries (toe, the maximum toe distances, the Galileo
// "toe not yet passed" rule) and outside them, so the nullopt cases are compared too.
#include "core/rtklib/broadcast_orbit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/rtklib/navigation.hpp"
#include "core/rtklib/satellite_states.hpp"
#include "sim/gnss_constellation.hpp"
#include "tests/test_data.hpp"

namespace livgo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The agreement asked of the reimplementation: RTKLIB's results to rounding.
constexpr double kPositionTolerance = 1e-6;  // m
constexpr double kVelocityTolerance = 1e-6;  // m/s
constexpr double kClockTolerance = 1e-15;    // s, and s/s for the drift
constexpr int kMaxReportedMismatches = 10;

// How far after teph the signal left: what a receiver tag minus a pseudorange gives.
constexpr double kSignalTravel = 0.0753;

// Largest |toe - teph| RTKLIB b34's seleph/selgeph accepts, s (written out here, not taken
// from the code under test).
double selection_limit_s(GnssSystem system) {
  switch (system) {
    case GnssSystem::galileo:
      return 14400.0;
    case GnssSystem::beidou:
      return 21601.0;
    case GnssSystem::glonass:
      return 1800.0;
    default:
      return 7201.0;  // GPS, QZSS, IRNSS
  }
}

std::string describe(SatelliteId sat, Time t, Time teph) {
  return sat.to_string() + " t=" + t.to_iso_gpst() + " teph=" + teph.to_iso_gpst();
}

// Empty when both agree; otherwise what differs.
std::string mismatch(const std::optional<rtk::SatelliteState>& ours,
                     const std::optional<rtk::SatelliteState>& rtklib) {
  std::ostringstream out;
  out << std::setprecision(17);
  if (ours.has_value() != rtklib.has_value()) {
    out << (ours ? "we give a state, RTKLIB none" : "RTKLIB gives a state, we none");
    return out.str();
  }
  if (!ours) return "";
  const double dp = (ours->position_ecef - rtklib->position_ecef).lpNorm<Eigen::Infinity>();
  const double dv = (ours->velocity_ecef - rtklib->velocity_ecef).lpNorm<Eigen::Infinity>();
  const double dc = std::fabs(ours->clock_bias_s - rtklib->clock_bias_s);
  const double dd = std::fabs(ours->clock_drift_sps - rtklib->clock_drift_sps);
  // NaN compares false everywhere: ask for agreement, not for the absence of disagreement.
  if (!(dp <= kPositionTolerance)) out << " position differs by " << dp << " m;";
  if (!(dv <= kVelocityTolerance)) out << " velocity differs by " << dv << " m/s;";
  if (!(dc <= kClockTolerance)) {
    out << " clock " << ours->clock_bias_s << " vs " << rtklib->clock_bias_s << ";";
  }
  if (!(dd <= kClockTolerance)) {
    out << " drift " << ours->clock_drift_sps << " vs " << rtklib->clock_drift_sps << ";";
  }
  if (ours->variance_m2 != rtklib->variance_m2) {
    out << " variance " << ours->variance_m2 << " vs " << rtklib->variance_m2 << ";";
  }
  if (ours->health_flags != rtklib->health_flags) {
    out << " health " << ours->health_flags << " vs " << rtklib->health_flags << ";";
  }
  if (ours->sat != rtklib->sat) out << " satellite " << ours->sat.to_string() << ";";
  return out.str();
}

// Runs the comparisons and counts what they saw, so a test that compared nothing, or never
// reached a case without ephemeris, fails instead of passing vacuously.
class Comparison {
 public:
  explicit Comparison(const rtk::Navigation& navigation) : navigation_(navigation) {}

  void at(SatelliteId sat, Time t, Time teph) {
    if (mismatches_ >= kMaxReportedMismatches) return;
    const auto ours = rtk::broadcast_satellite_state(navigation_, sat, t, teph);
    const auto rtklib = rtk::rtklib_satellite_state(navigation_, sat, t, teph);
    const std::string what = mismatch(ours, rtklib);
    if (!what.empty()) {
      ADD_FAILURE() << describe(sat, t, teph) << ": " << what;
      if (++mismatches_ == kMaxReportedMismatches) {
        ADD_FAILURE() << "(further mismatches not shown)";
      }
    }
    // The public entry point is this evaluation (it keeps satpos for SBAS only).
    const auto pub = rtk::satellite_state(navigation_, sat, t, teph);
    if (pub.has_value() != ours.has_value() || (pub && pub->position_ecef != ours->position_ecef)) {
      ADD_FAILURE() << describe(sat, t, teph)
                    << ": satellite_state is not broadcast_satellite_state";
    }
    if (!rtklib) {
      ++without_ephemeris_;
    } else {
      ++states_;
      if (rtklib->health_flags != 0) ++unhealthy_;
    }
  }

  // A receiver epoch tagged `teph`: the signal left kSignalTravel earlier, and also the state
  // at the tag itself.
  void epoch(SatelliteId sat, Time teph) {
    at(sat, teph.add_seconds(-kSignalTravel), teph);
    at(sat, teph, teph);
  }

  int states() const { return states_; }
  int without_ephemeris() const { return without_ephemeris_; }
  int unhealthy() const { return unhealthy_; }

 private:
  const rtk::Navigation& navigation_;
  int states_ = 0, without_ephemeris_ = 0, unhealthy_ = 0, mismatches_ = 0;
};

struct Record {
  SatelliteId sat;
  Time toe;
};

std::vector<Record> records_of(const rtk::Navigation& navigation) {
  std::vector<Record> out;
  for (const auto& k : rtk::kepler_ephemerides(navigation)) out.push_back({k.sat, k.toe});
  for (const auto& g : rtk::glonass_ephemerides(navigation)) out.push_back({g.sat, g.toe});
  return out;
}

// Every satellite every 5 min (every other epoch off the whole second) from 6.5 h before the
// first toe to 6.5 h after the last, beyond every system's selection limit; then, for every
// record, the instants on both sides of toe and of the selection limits.
void compare_everywhere(const rtk::Navigation& navigation, Comparison& compare) {
  const std::vector<Record> records = records_of(navigation);
  ASSERT_FALSE(records.empty());
  const auto [first, last] =
      std::minmax_element(records.begin(), records.end(),
                          [](const Record& a, const Record& b) { return a.toe < b.toe; });
  constexpr std::int64_t kHourNs = 3600LL * Time::kNsPerSecond;
  const Time start = Time::from_ns((first->toe.ns() / kHourNs) * kHourNs).add_seconds(-6.5 * 3600);
  const Time end = last->toe.add_seconds(6.5 * 3600);

  for (const SatelliteId sat : rtk::satellites_in(navigation)) {
    if (sat.system == GnssSystem::sbas) continue;  // not reimplemented (satpos serves them)
    int k = 0;
    for (Time t = start; t <= end; t = t.add_seconds(300.0), ++k) {
      compare.epoch(sat, k % 2 ? t.add_seconds(0.123456789) : t);
    }
  }
  for (const Record& r : records) {
    const double limit = selection_limit_s(r.sat.system);
    for (const double side : {-1.0, 1.0}) {
      compare.epoch(r.sat, r.toe.add_ns(static_cast<std::int64_t>(side)));
      for (const double offset : {1e-3, limit - 1e-3, limit, limit + 1e-3}) {
        compare.epoch(r.sat, r.toe.add_seconds(side * offset));
      }
    }
    compare.epoch(r.sat, r.toe);
  }
}

// ---- ephemerides the simulator makes ----

TEST(BroadcastOrbit, SimulatedConstellationMatchesRtklib) {
  sim::GnssConstellationOptions options;  // GPS, GLONASS, Galileo, BeiDou MEO
  options.duration_s = 7200.0;
  const sim::GnssConstellation c = sim::generate_constellation(options);
  const rtk::Navigation navigation = rtk::make_navigation(c.kepler, c.glonass, c.klobuchar);
  Comparison compare(navigation);
  compare_everywhere(navigation, compare);
  EXPECT_GT(compare.states(), 10000);
  EXPECT_GT(compare.without_ephemeris(), 1000);
}

// ---- hand-made records for what the simulator does not make ----

const Time kBase = Time::from_gpst_calendar(2024, 6, 1, 0, 0, 0);

rtk::KeplerEphemeris kepler(const char* name, Time toe, double semi_major_axis_m,
                            double inclination_deg, double node_deg, double anomaly_deg) {
  rtk::KeplerEphemeris k;
  k.sat = *SatelliteId::parse(name);
  const double prn = k.sat.prn;
  k.toe = toe;
  k.toc = toe.add_seconds(-30.0);  // clock polynomial about another instant than the orbit
  k.ttr = toe.add_seconds(-600.0);
  k.iode = 3 + k.sat.prn + static_cast<int>(diff_seconds(toe, kBase) / 3600.0);
  k.iodc = k.iode;
  k.code = k.sat.system == GnssSystem::galileo ? 517 : 0;  // I/NAV
  k.ura = k.sat.system == GnssSystem::galileo ? 100 : 2;
  k.A = semi_major_axis_m;
  k.e = 0.0123 + 0.0007 * prn;
  k.i0 = inclination_deg * kDeg;
  k.omg = 0.8 + 0.05 * prn;
  k.OMG0 = node_deg * kDeg;
  k.M0 = anomaly_deg * kDeg;
  k.delta_n = 4.1e-9;
  k.OMG_dot = -7.9e-9;
  k.i_dot = 2.3e-10;
  k.cuc = 1.7e-6;
  k.cus = -3.1e-6;
  k.crc = 187.5;
  k.crs = -23.4;
  k.cic = -9.3e-8;
  k.cis = 4.4e-8;
  k.af0 = -2.7e-4 + 1e-5 * prn;
  k.af1 = -3.4e-12;
  k.af2 = 1.5e-19;
  k.tgd0 = -3.1e-9;
  k.tgd1 = 1.2e-9;
  return k;
}

rtk::GlonassEphemeris glonass(const char* name, int channel, Time toe, double phase_deg) {
  constexpr double kRadius = 25508e3, kOmegaEarth = 7.292115e-5;
  const double inc = 64.8 * kDeg, u = phase_deg * kDeg;
  const double speed = std::sqrt(3.9860044e14 / kRadius);
  const Eigen::Vector3d p(kRadius * std::cos(u), kRadius * std::sin(u) * std::cos(inc),
                          kRadius * std::sin(u) * std::sin(inc));
  const Eigen::Vector3d v_inertial(-speed * std::sin(u), speed * std::cos(u) * std::cos(inc),
                                   speed * std::cos(u) * std::sin(inc));
  rtk::GlonassEphemeris g;
  g.sat = *SatelliteId::parse(name);
  g.toe = toe;
  g.tof = toe.add_seconds(-900.0);
  g.frequency_channel = channel;
  g.iode = 1 + static_cast<int>(diff_seconds(toe, kBase) / 900.0);
  g.position = p;
  g.velocity = v_inertial - Eigen::Vector3d(0, 0, kOmegaEarth).cross(p);
  g.tau_n = -4.1e-5;
  g.gamma = 1.8e-12;
  return g;
}

TEST(BroadcastOrbit, OtherOrbitsSelectionsAndFlagsMatchRtklib) {
  std::vector<rtk::KeplerEphemeris> k;
  std::vector<rtk::GlonassEphemeris> g;
  const Time bdt_hour = kBase.add_seconds(14.0);  // 00:00:00 BDT
  for (int set = 0; set < 2; ++set) {
    const double h = 3600.0 * set;
    // BeiDou GEO (C01-C05 and, in b34, C59-C63: the -5 deg frame) and an IGSO.
    for (const char* geo : {"C01", "C03", "C05", "C59", "C62"}) {
      k.push_back(kepler(geo, bdt_hour.add_seconds(h), 42164.2e3, 1.7, 80.0 + 20.0 * set, 40.0));
    }
    k.push_back(kepler("C06", bdt_hour.add_seconds(h), 42164.2e3, 55.0, 120.0, 200.0));
    // QZSS (IGSO-like, larger eccentricity), IRNSS.
    rtk::KeplerEphemeris j = kepler("J01", kBase.add_seconds(2 * h), 42164.2e3, 41.0, 200.0, 10.0);
    j.e = 0.075;
    k.push_back(j);
    k.push_back(kepler("J03", kBase.add_seconds(2 * h), 42164.2e3, 0.1, 140.0, 10.0));
    k.push_back(kepler("I02", kBase.add_seconds(2 * h), 42164.2e3, 29.0, 55.0, 300.0));
  }
  // GPS: the URA index table and beyond it, an unhealthy record, no orbit (A = 0), and an
  // eccentric orbit that needs many Kepler iterations.
  const int uras[] = {-1, 0, 3, 7, 14, 15, 20};
  for (int i = 0; i < 7; ++i) {
    rtk::KeplerEphemeris r =
        kepler(("G" + std::to_string(10 + i)).c_str(), kBase, 26559.7e3, 55.0, 30.0 * i, 25.0 * i);
    r.ura = uras[i];
    k.push_back(r);
  }
  rtk::KeplerEphemeris sick = kepler("G20", kBase, 26559.7e3, 55.0, 10.0, 10.0);
  sick.health = 1;
  k.push_back(sick);
  rtk::KeplerEphemeris empty = kepler("G21", kBase, 26559.7e3, 55.0, 10.0, 10.0);
  empty.A = 0.0;
  k.push_back(empty);
  rtk::KeplerEphemeris eccentric = kepler("G22", kBase, 26559.7e3, 63.4, 10.0, 3.0);
  eccentric.e = 0.72;
  k.push_back(eccentric);
  // Galileo: the SISA ranges and NAPA; F/NAV-only records, which RTKLIB's default skips, one
  // alone and one between I/NAV records of the same satellite.
  const int sisas[] = {0, 49, 50, 74, 75, 99, 100, 125, 126, 255};
  for (int i = 0; i < 10; ++i) {
    rtk::KeplerEphemeris r = kepler(("E" + std::to_string(11 + i)).c_str(),
                                    kBase.add_seconds(-600.0), 29599.8e3, 56.0, 36.0 * i, 20.0 * i);
    r.ura = sisas[i];
    k.push_back(r);
  }
  rtk::KeplerEphemeris fnav = kepler("E30", kBase, 29599.8e3, 56.0, 200.0, 100.0);
  fnav.code = 258;  // F/NAV E5a-I, clock for E5a/E1
  k.push_back(fnav);
  for (int i = 0; i < 3; ++i) {
    rtk::KeplerEphemeris r =
        kepler("E31", kBase.add_seconds(600.0 * i), 29599.8e3, 56.0, 250.0, 150.0);
    r.code = i == 1 ? 258 : 513;
    r.iode = 40 + i;
    k.push_back(r);
  }
  // GLONASS: luni-solar acceleration, an unhealthy satellite, records 30 min apart.
  const Time glo_toe = kBase.add_seconds(15 * 60 + 18);  // 00:15 UTC
  for (int set = 0; set < 3; ++set) {
    rtk::GlonassEphemeris r =
        glonass("R21", 2, glo_toe.add_seconds(1800.0 * set), 20.0 + 7.0 * set);
    r.acceleration = Eigen::Vector3d(1.9e-6, -2.8e-6, 3.7e-6);
    g.push_back(r);
  }
  rtk::GlonassEphemeris glo_sick = glonass("R22", -4, glo_toe, 140.0);
  glo_sick.health = 1;
  g.push_back(glo_sick);

  const rtk::Navigation navigation = rtk::make_navigation(k, g, {});
  Comparison compare(navigation);
  compare_everywhere(navigation, compare);
  EXPECT_GT(compare.states(), 1000);
  EXPECT_GT(compare.without_ephemeris(), 1000);
  EXPECT_GT(compare.unhealthy(), 10);

  // What the cases above are for, spelled out at one instant.
  const Time t = kBase.add_seconds(60.0);
  const auto geo = rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("C01"), t, t);
  ASSERT_TRUE(geo);
  EXPECT_NEAR(geo->position_ecef.norm(), 42164.2e3, 1200e3);  // e <= 0.013
  EXPECT_LT(geo->velocity_ecef.norm(), 600.0);  // nearly fixed over the earth (MEO: 3 km/s)
  const auto none = rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("G21"), t, t);
  ASSERT_TRUE(none);  // RTKLIB gives an all-zero state for A = 0
  EXPECT_EQ(none->position_ecef, Eigen::Vector3d::Zero());
  EXPECT_EQ(none->clock_bias_s, 0.0);
  const auto sick_state =
      rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("G20"), t, t);
  ASSERT_TRUE(sick_state);
  EXPECT_FALSE(sick_state->healthy());
  EXPECT_FALSE(rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("E30"), t, t));
  const auto sisa = rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("E17"), t, t);
  ASSERT_TRUE(sisa);
  EXPECT_DOUBLE_EQ(sisa->variance_m2, 2.0 * 2.0);  // SISA index 100: 2.00 m
  const auto ura15 = rtk::broadcast_satellite_state(navigation, *SatelliteId::parse("G15"), t, t);
  ASSERT_TRUE(ura15);
  EXPECT_EQ(ura15->variance_m2, 6144.0 * 6144.0);  // b34: index 15 is "no accuracy"
}

// ---- real navigation files ----

TEST(BroadcastOrbit, SeptentrioNavigationFileMatchesRtklib) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/base.nav");
  const rtk::Navigation navigation =
      rtk::read_rinex_nav({test::shared_data("gnss/septentrio_static/base.nav")});
  Comparison compare(navigation);
  compare_everywhere(navigation, compare);
  EXPECT_GT(compare.states(), 1000);
  EXPECT_GT(compare.without_ephemeris(), 1000);
}

TEST(BroadcastOrbit, GeonetNavigationFilesMatchRtklib) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05n");
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/30400920.05n");
  const std::string dir = test::shared_data("gnss/geonet_0759_static/");
  // Both stations' files together: the same broadcast records twice, as merged logs have them.
  const rtk::Navigation navigation =
      rtk::read_rinex_nav({dir + "07590920.05n", dir + "30400920.05n"});
  Comparison compare(navigation);
  compare_everywhere(navigation, compare);
  EXPECT_GT(compare.states(), 1000);
  EXPECT_GT(compare.without_ephemeris(), 1000);
}

}  // namespace
}  // namespace livgo

namespace livgo::rtk {
namespace {

// RTKLIB's satexclude masks QZSS's bit 0 (its L1C/B signal's health); every other bit counts.
TEST(SatelliteHealth, QzssBitZeroIsNotTheSatellites) {
  SatelliteState s;
  s.sat = SatelliteId{GnssSystem::qzss, 2};
  s.health_flags = 1;
  EXPECT_TRUE(s.healthy());
  s.health_flags = 3;
  EXPECT_FALSE(s.healthy());
  s.sat = SatelliteId{GnssSystem::gps, 2};
  s.health_flags = 1;
  EXPECT_FALSE(s.healthy());
  s.health_flags = 0;
  EXPECT_TRUE(s.healthy());
}

}  // namespace
}  // namespace livgo::rtk
