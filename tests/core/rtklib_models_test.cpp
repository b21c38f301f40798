// The RTKLIB-backed models the simulator and the GNSS engine share: Navigation from plain
// ephemerides and back, satellite states, atmosphere, and the RINEX 3.04 writers checked
// against the adapter's readers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"
#include "core/rtklib/rinex_writer.hpp"
#include "core/rtklib/satellite_states.hpp"

namespace livgo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Time kEpoch = Time::from_gpst_calendar(2024, 6, 1, 0, 0, 18);  // 00:00:00 UTC

double q(double v) { return rtk::rinex_nav_value(v); }

// A plausible healthy record on a circular-ish orbit; every value representable in RINEX.
rtk::KeplerEphemeris kepler(GnssSystem system, int prn, Time toe, double node_deg,
                            double mean_anomaly_deg, double semi_major_axis_m,
                            double inclination_deg) {
  rtk::KeplerEphemeris k;
  k.sat = SatelliteId{system, static_cast<std::uint8_t>(prn)};
  k.toe = toe;
  k.toc = toe;
  k.ttr = system == GnssSystem::gps ? toe.add_seconds(-7200.0) : toe;
  k.iode = 17 + prn;
  k.iodc = system == GnssSystem::galileo ? 0 : k.iode;  // RINEX has no Galileo IODC
  k.health = 0;
  k.code = system == GnssSystem::gps ? 1 : system == GnssSystem::galileo ? 517 : 0;
  k.ura = system == GnssSystem::galileo ? 100 : 0;
  const double sqrt_a = q(std::sqrt(semi_major_axis_m));
  k.A = sqrt_a * sqrt_a;
  k.e = q(0.0042 + 0.0001 * prn);
  k.i0 = q(inclination_deg * kPi / 180.0);
  k.omg = q(0.7 + 0.1 * prn);
  k.OMG0 = q(node_deg * kPi / 180.0);
  k.M0 = q(mean_anomaly_deg * kPi / 180.0);
  k.delta_n = q(4.3e-9);
  k.OMG_dot = q(-8.1e-9);
  k.i_dot = q(1.2e-10);
  k.cuc = q(-2.1e-6);
  k.cus = q(5.3e-6);
  k.crc = q(231.5);
  k.crs = q(-41.25);
  k.cic = q(1.1e-7);
  k.cis = q(-6.7e-8);
  k.af0 = q(3.2e-5 * (prn % 2 ? 1 : -1));
  k.af1 = q(1.1e-12);
  k.af2 = 0.0;
  k.tgd0 = q(-4.66e-9);
  k.tgd1 = system == GnssSystem::gps ? 0.0 : q(-5.12e-9);
  k.fit_hours = system == GnssSystem::gps ? 4.0 : 0.0;  // RINEX: spare for GAL/BDS
  return k;
}

rtk::GlonassEphemeris glonass(int prn, int channel, Time toe, double phase_deg) {
  constexpr double kRadius = 25508e3, kOmegaEarth = 7.292115e-5;
  const double inc = 64.8 * kPi / 180.0, u = phase_deg * kPi / 180.0;
  const double speed = std::sqrt(3.9860044e14 / kRadius);
  const Eigen::Vector3d p(kRadius * std::cos(u), kRadius * std::sin(u) * std::cos(inc),
                          kRadius * std::sin(u) * std::sin(inc));
  const Eigen::Vector3d v_inertial(-speed * std::sin(u), speed * std::cos(u) * std::cos(inc),
                                   speed * std::cos(u) * std::sin(inc));
  const Eigen::Vector3d v = v_inertial - Eigen::Vector3d(0, 0, kOmegaEarth).cross(p);
  rtk::GlonassEphemeris g;
  g.sat = SatelliteId{GnssSystem::glonass, static_cast<std::uint8_t>(prn)};
  g.toe = toe;
  g.tof = toe.add_seconds(-900.0);
  g.frequency_channel = channel;
  // What a RINEX reader derives from toe: the quarter hour of UTC+3h in the day.
  const double utc_tow = std::fmod(diff_seconds(toe, Time()) - toe.leap_seconds(), 604800.0);
  g.iode = static_cast<int>(std::fmod(utc_tow + 10800.0, 86400.0) / 900.0 + 0.5);
  for (int i = 0; i < 3; ++i) {
    g.position[i] = q(p[i] / 1e3) * 1e3;
    g.velocity[i] = q(v[i] / 1e3) * 1e3;
  }
  g.tau_n = q(-4.1e-5 + 1e-6 * prn);
  g.gamma = q(1.8e-12);
  return g;
}

rtk::KlobucharParameters klobuchar() {
  rtk::KlobucharParameters k;
  const double a[4] = {1.025e-8, 1.490e-8, -5.960e-8, -1.192e-7};
  const double b[4] = {8.806e4, 4.915e4, -1.311e5, -3.277e5};
  for (int i = 0; i < 4; ++i) {
    k.alpha[i] = a[i];
    k.beta[i] = b[i];
  }
  return k;
}

// GPS, Galileo, BeiDou (BDT-hour toe), GLONASS (toe on UTC quarter hours).
struct Fixture {
  std::vector<rtk::KeplerEphemeris> kepler_records;
  std::vector<rtk::GlonassEphemeris> glonass_records;
  Fixture() {
    for (int prn = 1; prn <= 4; ++prn) {
      for (int set = 0; set < 2; ++set) {
        const Time toe = Time::from_gpst_calendar(2024, 6, 1, 0, 0, 0).add_seconds(7200.0 * set);
        kepler_records.push_back(
            kepler(GnssSystem::gps, prn, toe, 60.0 * prn, 40.0 * prn, 26559.7e3, 55.0));
      }
      const Time gal_toe = Time::from_gpst_calendar(2024, 5, 31, 23, 50, 0);
      kepler_records.push_back(
          kepler(GnssSystem::galileo, prn + 10, gal_toe, 120.0 * prn, 30.0 * prn, 29599.8e3, 56.0));
      const Time bds_toe = Time::from_gpst_calendar(2024, 6, 1, 0, 0, 14);  // 00:00:00 BDT
      kepler_records.push_back(kepler(GnssSystem::beidou, prn + 20, bds_toe, 120.0 * prn + 40.0,
                                      45.0 * prn, 27906.1e3, 55.0));
      const Time glo_toe = Time::from_gpst_calendar(2024, 6, 1, 0, 15, 18);  // 00:15 UTC
      glonass_records.push_back(glonass(prn, prn - 5, glo_toe, 45.0 * prn));
    }
  }
  rtk::Navigation navigation() const {
    return rtk::make_navigation(kepler_records, glonass_records, klobuchar());
  }
};

template <class T>
std::vector<T> sorted(std::vector<T> v) {
  std::sort(v.begin(), v.end(),
            [](const T& a, const T& b) { return a.sat != b.sat ? a.sat < b.sat : a.toe < b.toe; });
  return v;
}

void expect_same(const rtk::KeplerEphemeris& a, const rtk::KeplerEphemeris& b) {
  const std::string id = a.sat.to_string();
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.toe, b.toe) << id;
  EXPECT_EQ(a.toc, b.toc) << id;
  EXPECT_EQ(a.ttr, b.ttr) << id;
  EXPECT_EQ(a.week, b.week) << id;
  EXPECT_EQ(a.toe_tow, b.toe_tow) << id;
  EXPECT_EQ(a.iode, b.iode) << id;
  EXPECT_EQ(a.iodc, b.iodc) << id;
  EXPECT_EQ(a.health, b.health) << id;
  EXPECT_EQ(a.code, b.code) << id;
  EXPECT_EQ(a.ura, b.ura) << id;
  const double fa[] = {a.A,       a.e,     a.i0,  a.omg, a.OMG0, a.M0,   a.delta_n,
                       a.OMG_dot, a.i_dot, a.cuc, a.cus, a.crc,  a.crs,  a.cic,
                       a.cis,     a.af0,   a.af1, a.af2, a.tgd0, a.tgd1, a.fit_hours};
  const double fb[] = {b.A,       b.e,     b.i0,  b.omg, b.OMG0, b.M0,   b.delta_n,
                       b.OMG_dot, b.i_dot, b.cuc, b.cus, b.crc,  b.crs,  b.cic,
                       b.cis,     b.af0,   b.af1, b.af2, b.tgd0, b.tgd1, b.fit_hours};
  for (size_t i = 0; i < std::size(fa); ++i) EXPECT_EQ(fa[i], fb[i]) << id << " field " << i;
}

void expect_same(const rtk::GlonassEphemeris& a, const rtk::GlonassEphemeris& b) {
  const std::string id = a.sat.to_string();
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.toe, b.toe) << id;
  EXPECT_EQ(a.tof, b.tof) << id;
  EXPECT_EQ(a.frequency_channel, b.frequency_channel) << id;
  EXPECT_EQ(a.iode, b.iode) << id;
  EXPECT_EQ(a.health, b.health) << id;
  EXPECT_EQ(a.age, b.age) << id;
  EXPECT_EQ(a.position, b.position) << id;
  EXPECT_EQ(a.velocity, b.velocity) << id;
  EXPECT_EQ(a.acceleration, b.acceleration) << id;
  EXPECT_EQ(a.tau_n, b.tau_n) << id;
  EXPECT_EQ(a.gamma, b.gamma) << id;
  EXPECT_EQ(a.delta_tau_n, b.delta_tau_n) << id;
}

// A scratch folder per test, removed with everything in it.
class TempDir {
 public:
  TempDir()
      : dir_(std::filesystem::temp_directory_path() /
             ("livgo_rtklib_models_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

// Receiver on the WGS84 ellipsoid, computed here, not by the code under test.
Eigen::Vector3d ecef_of(double lat_deg, double lon_deg, double h) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double lat = lat_deg * kPi / 180.0, lon = lon_deg * kPi / 180.0;
  const double n = a / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - e2) + h) * std::sin(lat)};
}

// ---- Navigation ----

TEST(Navigation, RoundTripThroughNavT) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  EXPECT_EQ(nav.num_ephemerides(), f.kepler_records.size());
  EXPECT_EQ(nav.num_glonass_ephemerides(), f.glonass_records.size());

  auto expected = sorted(f.kepler_records);
  // make_navigation derives week/toe_tow from toe with RTKLIB's per-system convention.
  for (auto& k : expected) {
    const WeekTow gps = k.toe.to_week_tow();
    if (k.sat.system == GnssSystem::beidou) {
      k.week = gps.week - 1356;    // BDT week
      k.toe_tow = gps.tow - 14.0;  // BDT = GPST - 14 s
    } else {
      k.week = gps.week;  // GPS and Galileo (RINEX 3 Galileo week = GPS week)
      k.toe_tow = gps.tow;
    }
  }
  const auto back = sorted(rtk::kepler_ephemerides(nav));
  ASSERT_EQ(back.size(), expected.size());
  for (size_t i = 0; i < back.size(); ++i) expect_same(expected[i], back[i]);

  const auto glo = sorted(rtk::glonass_ephemerides(nav));
  const auto glo_expected = sorted(f.glonass_records);
  ASSERT_EQ(glo.size(), glo_expected.size());
  for (size_t i = 0; i < glo.size(); ++i) expect_same(glo_expected[i], glo[i]);

  const auto k = rtk::klobuchar_parameters(nav);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(k.alpha[i], klobuchar().alpha[i]);
    EXPECT_EQ(k.beta[i], klobuchar().beta[i]);
  }
  EXPECT_EQ(nav.glonass_channel(3), -2);
}

TEST(Navigation, EphemerisWeekConventions) {
  const Time t = Time::from_week_tow(2316, 100.0);
  EXPECT_EQ(rtk::ephemeris_week_tow(GnssSystem::gps, t).week, 2316);
  EXPECT_DOUBLE_EQ(rtk::ephemeris_week_tow(GnssSystem::galileo, t).tow, 100.0);
  EXPECT_EQ(rtk::ephemeris_week_tow(GnssSystem::beidou, t).week, 960);
  EXPECT_DOUBLE_EQ(rtk::ephemeris_week_tow(GnssSystem::beidou, t).tow, 86.0);
  // 10 s into the GPS week is still the previous BDT week.
  const WeekTow early =
      rtk::ephemeris_week_tow(GnssSystem::beidou, Time::from_week_tow(2316, 10.0));
  EXPECT_EQ(early.week, 959);
  EXPECT_DOUBLE_EQ(early.tow, 604796.0);
}

TEST(Navigation, RinexValueKeepsTwelveDigits) {
  EXPECT_EQ(rtk::rinex_nav_value(5153.7000000000001), 5153.7);
  EXPECT_NEAR(rtk::rinex_nav_value(3.14159265358979), 3.14159265359, 1e-15);
  EXPECT_EQ(rtk::rinex_nav_value(-1.23456e-9, 4), -1.235e-9);
  EXPECT_EQ(rtk::rinex_nav_value(0.0), 0.0);
  const double v = rtk::rinex_nav_value(0.9999999999999);  // mantissa rounds up a digit
  EXPECT_EQ(v, 1.0);
  EXPECT_EQ(rtk::rinex_nav_value(v), v);
}

TEST(Navigation, RejectsBadInput) {
  rtk::GlonassEphemeris g = glonass(1, 1, kEpoch, 0.0);
  g.frequency_channel = 9;
  EXPECT_THROW(rtk::make_navigation({}, {g}, {}), Error);
  rtk::KeplerEphemeris k = kepler(GnssSystem::gps, 1, kEpoch, 0, 0, 26559.7e3, 55.0);
  k.sat.system = GnssSystem::glonass;
  EXPECT_THROW(rtk::make_navigation({k}, {}, {}), Error);
}

// ---- Satellite states ----

TEST(SatelliteStates, RadiusSpeedAndContinuity) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  struct Expect {
    GnssSystem system;
    double radius_m;
    double mu;
  };
  const Expect expect[] = {{GnssSystem::gps, 26559.7e3, 3.986005e14},
                           {GnssSystem::galileo, 29599.8e3, 3.986004418e14},
                           {GnssSystem::beidou, 27906.1e3, 3.986004418e14},
                           {GnssSystem::glonass, 25508e3, 3.9860044e14}};
  const Eigen::Vector3d omega(0, 0, rtk::kEarthRotationRate);
  const auto sats = rtk::satellites_in(nav);
  ASSERT_EQ(sats.size(), 16u);
  for (const SatelliteId sat : sats) {
    const Expect& e = *std::find_if(std::begin(expect), std::end(expect),
                                    [&](const Expect& x) { return x.system == sat.system; });
    for (double dt = 0.0; dt <= 1200.0; dt += 300.0) {
      const Time t = kEpoch.add_seconds(dt);
      const auto s = rtk::satellite_state(nav, sat, t);
      ASSERT_TRUE(s) << sat.to_string();
      EXPECT_TRUE(s->healthy());
      EXPECT_EQ(s->sat, sat);
      // Within the orbit's eccentricity (<= 0.0046 here: 125 km) plus harmonic terms.
      EXPECT_NEAR(s->position_ecef.norm(), e.radius_m, 200e3) << sat.to_string();
      // Inertial speed ~ sqrt(mu / a): 3.87 km/s GPS, 3.67 Galileo, 3.78 BeiDou, 3.95 GLONASS.
      const double inertial = (s->velocity_ecef + omega.cross(s->position_ecef)).norm();
      EXPECT_NEAR(inertial, std::sqrt(e.mu / e.radius_m), 30.0) << sat.to_string();
      EXPECT_LT(std::fabs(s->clock_bias_s), 1e-3);
      EXPECT_LT(s->variance_m2, 100.0);
      // Continuous: positions 1 s apart agree with the velocity (central difference).
      const auto before = rtk::satellite_state(nav, sat, t.add_seconds(-1.0), t);
      const auto after = rtk::satellite_state(nav, sat, t.add_seconds(1.0), t);
      ASSERT_TRUE(before && after);
      EXPECT_LT(((after->position_ecef - before->position_ecef) / 2.0 - s->velocity_ecef).norm(),
                1e-3)
          << sat.to_string();
      EXPECT_NEAR((after->clock_bias_s - before->clock_bias_s) / 2.0, s->clock_drift_sps, 1e-13);
    }
  }
  // At its toe a GLONASS state is the broadcast state vector.
  const auto& g = f.glonass_records.front();
  const auto at_toe = rtk::satellite_state(nav, g.sat, g.toe);
  ASSERT_TRUE(at_toe);
  EXPECT_LT((at_toe->position_ecef - g.position).norm(), 1e-6);
  EXPECT_NEAR(at_toe->clock_bias_s, -g.tau_n, 1e-15);
}

TEST(SatelliteStates, NoEphemerisMeansNothing) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  EXPECT_FALSE(
      rtk::satellite_state(nav, SatelliteId{GnssSystem::gps, 1}, kEpoch.add_seconds(86400.0)));
  EXPECT_FALSE(rtk::satellite_state(nav, SatelliteId{GnssSystem::gps, 30}, kEpoch));
  // RTKLIB uses a Galileo record only after its toe (23:50 here).
  const SatelliteId e11{GnssSystem::galileo, 11};
  EXPECT_FALSE(rtk::satellite_state(nav, e11, Time::from_gpst_calendar(2024, 5, 31, 23, 49, 0)));
  EXPECT_TRUE(rtk::satellite_state(nav, e11, Time::from_gpst_calendar(2024, 5, 31, 23, 51, 0)));

  auto records = f.kepler_records;
  for (auto& k : records) k.health = 1;
  const auto unhealthy = rtk::make_navigation(records, {}, {});
  const auto s = rtk::satellite_state(unhealthy, SatelliteId{GnssSystem::gps, 1}, kEpoch);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->healthy());
}

TEST(SatelliteStates, SignalsAndCodeBiases) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  const double c = kSpeedOfLight;
  const SatelliteId g1{GnssSystem::gps, 1}, e11{GnssSystem::galileo, 11},
      c21{GnssSystem::beidou, 21}, r3{GnssSystem::glonass, 3};
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, g1, {'1', 'C'}), 1575.42e6);
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, g1, {'2', 'L'}), 1227.60e6);
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, e11, {'7', 'Q'}), 1207.14e6);
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, c21, {'2', 'I'}), 1561.098e6);
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, r3, {'1', 'C'}), 1602e6 - 2 * 562.5e3);
  EXPECT_DOUBLE_EQ(rtk::signal_frequency_hz(nav, r3, {'2', 'C'}), 1246e6 - 2 * 437.5e3);
  EXPECT_EQ(rtk::signal_frequency_hz(nav, g1, {'9', 'Z'}), 0.0);

  const double tgd = f.kepler_records.front().tgd0, bgd = q(-5.12e-9);
  const double gamma_gps = std::pow(1575.42 / 1227.60, 2),
               gamma_gal = std::pow(1575.42 / 1207.14, 2);
  EXPECT_DOUBLE_EQ(rtk::satellite_code_bias_m(nav, g1, {'1', 'C'}), c * tgd);
  EXPECT_DOUBLE_EQ(rtk::satellite_code_bias_m(nav, g1, {'2', 'L'}), gamma_gps * c * tgd);
  EXPECT_DOUBLE_EQ(rtk::satellite_code_bias_m(nav, e11, {'1', 'C'}), c * bgd);
  EXPECT_NEAR(rtk::satellite_code_bias_m(nav, e11, {'7', 'Q'}), gamma_gal * c * bgd, 1e-12);
  EXPECT_DOUBLE_EQ(rtk::satellite_code_bias_m(nav, c21, {'2', 'I'}), c * tgd);
  EXPECT_DOUBLE_EQ(rtk::satellite_code_bias_m(nav, c21, {'7', 'I'}), c * bgd);
  EXPECT_EQ(rtk::satellite_code_bias_m(nav, r3, {'1', 'C'}), 0.0);  // dtaun 0
}

TEST(SatelliteStates, GeometricRangeIsGeodist) {
  const Eigen::Vector3d sat(15600e3, 7540e3, 20140e3), rx(-3947e3, 3364e3, 3699e3);
  Eigen::Vector3d los;
  const double r = rtk::geometric_range_m(sat, rx, &los);
  const double sagnac =
      rtk::kEarthRotationRate * (sat.x() * rx.y() - sat.y() * rx.x()) / kSpeedOfLight;
  EXPECT_NEAR(r, (sat - rx).norm() + sagnac, 1e-8);
  EXPECT_LT((los - (sat - rx).normalized()).norm(), 1e-15);
  EXPECT_LT(rtk::geometric_range_m(Eigen::Vector3d(1e3, 0, 0), rx), 0.0);
}

// ---- Atmosphere ----

TEST(Atmosphere, LookAnglesKlobucharSaastamoinen) {
  const double lat = 35.1, lon = 136.9;
  const Eigen::Vector3d rx = ecef_of(lat, lon, 100.0);
  // Up, north and east of the receiver, 20 000 km away.
  const double la = lat * kPi / 180.0, lo = lon * kPi / 180.0;
  const Eigen::Vector3d up(std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la));
  const Eigen::Vector3d east(-std::sin(lo), std::cos(lo), 0.0);
  const Eigen::Vector3d north = up.cross(east);
  const rtk::AzEl zenith = rtk::azimuth_elevation(rx, rx + 2e7 * up);
  EXPECT_NEAR(zenith.elevation_rad, kPi / 2, 1e-9);
  const rtk::AzEl ne =
      rtk::azimuth_elevation(rx, rx + 2e7 * (north + east + std::sqrt(2.0) * up).normalized());
  EXPECT_NEAR(ne.azimuth_rad, kPi / 4, 1e-9);
  EXPECT_NEAR(ne.elevation_rad, kPi / 4, 1e-9);

  const rtk::AzEl low{ne.azimuth_rad, 10.0 * kPi / 180.0};
  const double iono_zenith = rtk::klobuchar_delay_l1_m(klobuchar(), kEpoch, rx, zenith);
  const double iono_low = rtk::klobuchar_delay_l1_m(klobuchar(), kEpoch, rx, low);
  EXPECT_GT(iono_zenith, 1.5);  // >= 5 ns night floor
  EXPECT_LT(iono_zenith, 30.0);
  EXPECT_GT(iono_low / iono_zenith, 2.0);  // slant factor
  EXPECT_EQ(rtk::klobuchar_delay_l1_m(klobuchar(), kEpoch, rx, {0.0, -0.1}), 0.0);
  EXPECT_NEAR(rtk::iono_scale_from_l1(1227.60e6), std::pow(154.0 / 120.0, 2), 1e-12);

  const double tropo_zenith = rtk::saastamoinen_delay_m(kEpoch, rx, zenith);
  EXPECT_NEAR(tropo_zenith, 2.35, 0.15);
  EXPECT_NEAR(rtk::saastamoinen_delay_m(kEpoch, rx, low),
              tropo_zenith / std::sin(low.elevation_rad), 0.3);
  EXPECT_EQ(rtk::saastamoinen_delay_m(kEpoch, rx, {0.0, -0.1}), 0.0);
}

// ---- RINEX writers ----

rtk::ObservationFile sample_observations(const rtk::Navigation& nav) {
  rtk::ObservationFile file;
  file.station.marker_name = "LIVGO-SIM";
  file.station.receiver_type = "u-blox ZED-F9P";
  file.station.antenna_type = "ANN-MB-00";
  file.station.approx_position_ecef = ecef_of(35.1, 136.9, 100.0);
  file.station.antenna_delta = Eigen::Vector3d(0.01, -0.02, 0.1234);  // e, n, u
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::pair<SatelliteId, std::array<std::array<char, 2>, 2>> signals[] = {
      {{GnssSystem::gps, 3}, {{{'1', 'C'}, {'2', 'L'}}}},
      {{GnssSystem::glonass, 2}, {{{'1', 'C'}, {'2', 'C'}}}},
      {{GnssSystem::glonass, 4}, {{{'1', 'C'}, {'2', 'C'}}}},
      {{GnssSystem::galileo, 11}, {{{'1', 'C'}, {'7', 'Q'}}}},
      {{GnssSystem::beidou, 23}, {{{'2', 'I'}, {'7', 'I'}}}}};
  for (int i = 0; i < 20; ++i) {
    GnssEpoch epoch;
    epoch.t = kEpoch.add_ns(100'000'000LL * i);
    for (const auto& [sat, codes] : signals) {
      for (const auto& code : codes) {
        GnssObservation o;
        o.sat = sat;
        o.code = code;
        o.frequency_hz = rtk::signal_frequency_hz(nav, sat, code);
        o.pseudorange_m = 2.0e7 + 5e6 * u(rng);
        o.carrier_phase_cycles = o.pseudorange_m / o.wavelength_m() + 1e5 * (u(rng) - 0.5);
        o.doppler_hz = 8000.0 * (u(rng) - 0.5);
        o.cn0_dbhz = std::round((30.0 + 20.0 * u(rng)) * 1000.0) / 1000.0;
        o.lli = (i == 0 || u(rng) < 0.1) ? kLliSlip : 0;
        if (sat.prn == 4 && i % 3 == 0) o.doppler_hz = kNaN;  // missing observables
        if (sat.prn == 4 && i % 5 == 0) o.carrier_phase_cycles = kNaN;
        epoch.observations.push_back(o);
      }
    }
    file.epochs.push_back(epoch);
  }
  return file;
}

TEST(RinexWriter, ObservationRoundTrip) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  const rtk::ObservationFile written = sample_observations(nav);
  const TempDir dir;
  const std::string path = dir.path("round_trip.obs");
  rtk::write_rinex_obs(path, written);
  const rtk::ObservationFile read = rtk::read_rinex_obs(path, &nav);

  EXPECT_EQ(read.station.marker_name, written.station.marker_name);
  EXPECT_EQ(read.station.receiver_type, written.station.receiver_type);
  EXPECT_EQ(read.station.antenna_type, written.station.antenna_type);
  EXPECT_LT((read.station.approx_position_ecef - written.station.approx_position_ecef).norm(),
            1e-4);
  EXPECT_LT((read.station.antenna_delta - written.station.antenna_delta).norm(), 1e-4);
  ASSERT_EQ(read.epochs.size(), written.epochs.size());
  for (size_t i = 0; i < read.epochs.size(); ++i) {
    const auto& w = written.epochs[i];
    const auto& r = read.epochs[i];
    EXPECT_EQ(r.t, w.t) << i;
    ASSERT_EQ(r.observations.size(), w.observations.size()) << i;
    for (const auto& wo : w.observations) {
      const auto it =
          std::find_if(r.observations.begin(), r.observations.end(),
                       [&](const auto& o) { return o.sat == wo.sat && o.code == wo.code; });
      ASSERT_NE(it, r.observations.end()) << wo.sat.to_string() << wo.code_string();
      const std::string id = wo.sat.to_string() + wo.code_string();
      EXPECT_DOUBLE_EQ(it->frequency_hz, wo.frequency_hz) << id;
      EXPECT_NEAR(it->pseudorange_m, wo.pseudorange_m, 1e-3) << id;
      if (std::isnan(wo.carrier_phase_cycles)) {
        EXPECT_TRUE(std::isnan(it->carrier_phase_cycles)) << id;
      } else {
        EXPECT_LT(std::fabs(it->carrier_phase_cycles - wo.carrier_phase_cycles) * wo.wavelength_m(),
                  1e-3)
            << id;
        EXPECT_EQ(it->lli, wo.lli) << id;
      }
      if (std::isnan(wo.doppler_hz)) {
        EXPECT_TRUE(std::isnan(it->doppler_hz)) << id;
      } else {
        EXPECT_LT(std::fabs(it->doppler_hz - wo.doppler_hz) * wo.wavelength_m(), 1e-3) << id;
      }
      EXPECT_NEAR(it->cn0_dbhz, wo.cn0_dbhz, 1e-9) << id;
    }
  }
}

TEST(RinexWriter, NavigationRoundTripIsExact) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  const TempDir dir;
  const std::string path = dir.path("round_trip.nav");
  rtk::write_rinex_nav(path, nav);
  const rtk::Navigation read = rtk::read_rinex_nav({path});

  const auto a = sorted(rtk::kepler_ephemerides(nav)), b = sorted(rtk::kepler_ephemerides(read));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i]);
  const auto ga = sorted(rtk::glonass_ephemerides(nav)),
             gb = sorted(rtk::glonass_ephemerides(read));
  ASSERT_EQ(ga.size(), gb.size());
  for (size_t i = 0; i < ga.size(); ++i) expect_same(ga[i], gb[i]);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rtk::klobuchar_parameters(read).alpha[i], klobuchar().alpha[i]);
    EXPECT_EQ(rtk::klobuchar_parameters(read).beta[i], klobuchar().beta[i]);
  }
  // Hence bit-identical satellite states from the file.
  for (const SatelliteId sat : rtk::satellites_in(nav)) {
    const Time t = kEpoch.add_seconds(123.456);
    const auto s1 = rtk::satellite_state(nav, sat, t), s2 = rtk::satellite_state(read, sat, t);
    ASSERT_TRUE(s1 && s2) << sat.to_string();
    EXPECT_EQ(s1->position_ecef, s2->position_ecef) << sat.to_string();
    EXPECT_EQ(s1->clock_bias_s, s2->clock_bias_s) << sat.to_string();
  }
}

TEST(RinexWriter, UnwritablePathNamesTheFile) {
  const Fixture f;
  const rtk::Navigation nav = f.navigation();
  const std::string bad = "/nonexistent-livgo-dir/gnss.obs";
  try {
    rtk::write_rinex_obs(bad, sample_observations(nav));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), bad);
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
  }
  try {
    rtk::write_rinex_nav("/nonexistent-livgo-dir/gnss.nav", nav);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-livgo-dir/gnss.nav"), std::string::npos);
  }
  const TempDir dir;
  EXPECT_THROW(rtk::write_rinex_obs(dir.path("empty.obs"), rtk::ObservationFile{}), InputError);
  rtk::ObservationFile unknown = sample_observations(nav);
  unknown.epochs[0].observations[0].code = {'9', 'Z'};
  EXPECT_THROW(rtk::write_rinex_obs(dir.path("bad_code.obs"), unknown), InputError);
}

}  // namespace
}  // namespace livgo
