// The GNSS part of the simulator: generated constellations, observables checked against an
// independent recomputation from RTKLIB's satellite states, blockage/NLOS, elevation mask,
// cycle slips, clock jumps, determinism, and rnx2rtkp's SPP from the written RINEX files.
#include "sim/gnss_simulator.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"
#include "core/rtklib/rinex_writer.hpp"
#include "core/rtklib/satellite_states.hpp"
#include "sim/gnss_constellation.hpp"

namespace livgo::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kC = kSpeedOfLight;

const Eigen::Vector3d& nagoya() {
  static const Eigen::Vector3d p = geo::geodetic_to_ecef({35.1, 136.9, 100.0});
  return p;
}

struct Scenario {
  GnssConstellationOptions constellation_options;
  GnssConstellation constellation;
  std::shared_ptr<const rtk::Navigation> nav;
  Time start;

  explicit Scenario(double duration_s = 600.0) {
    constellation_options.duration_s = duration_s;
    constellation = generate_constellation(constellation_options);
    nav = std::make_shared<rtk::Navigation>(
        rtk::make_navigation(constellation.kepler, constellation.glonass, constellation.klobuchar));
    start = constellation_epoch(constellation_options);
  }
};

const Scenario& scenario() {
  static const Scenario s;
  return s;
}

GnssSimOptions noise_free() {
  GnssSimOptions o;
  o.enable_noise = false;
  o.clock_jumps = false;
  o.cycle_slip_rate_per_hour = 0.0;
  return o;
}

double isb_of(const GnssSimOptions& o, GnssSystem s) {
  switch (s) {
    case GnssSystem::glonass:
      return o.isb_glonass_m;
    case GnssSystem::galileo:
      return o.isb_galileo_m;
    case GnssSystem::beidou:
      return o.isb_beidou_m;
    default:
      return 0.0;
  }
}

// ---- the independent model: own light-time loop on the shared RTKLIB-backed models ----

struct Modelled {
  bool ok = false;
  double code_m = 0.0;   // pseudorange without noise/multipath
  double phase_m = 0.0;  // carrier phase in metres without ambiguity
  double elevation_rad = 0.0;
  rtk::SatelliteState sat;
  Eigen::Vector3d rx = Eigen::Vector3d::Zero();
};

// Reception at GPST tag + offset, antenna at antenna_at_tag + velocity * offset, receiver clock
// dtr_s, NLOS extra path extra_m.
Modelled model(const rtk::Navigation& nav, SatelliteId sat, std::array<char, 2> code, Time tag,
               double offset, const Eigen::Vector3d& antenna_at_tag,
               const Eigen::Vector3d& velocity, double dtr_s, double isb_m, double extra_m,
               Time model_time) {
  Modelled m;
  m.rx = antenna_at_tag + velocity * offset;
  const auto klobuchar = rtk::klobuchar_parameters(nav);
  double tau = 0.0, range = 0.0, iono = 0.0, tropo = 0.0;
  for (int i = 0; i < 10; ++i) {
    const Time tx = tag.add_seconds(offset - tau);
    const double rest = offset - tau - diff_seconds(tx, tag);
    auto s = rtk::satellite_state(nav, sat, tx, tag);
    if (!s) return m;
    s->position_ecef += s->velocity_ecef * rest;
    s->clock_bias_s += s->clock_drift_sps * rest;
    m.sat = *s;
    range = rtk::geometric_range_m(s->position_ecef, m.rx);
    const rtk::AzEl look = rtk::azimuth_elevation(m.rx, s->position_ecef);
    m.elevation_rad = look.elevation_rad;
    iono = rtk::klobuchar_delay_l1_m(klobuchar, model_time, m.rx, look);
    tropo = rtk::saastamoinen_delay_m(model_time, m.rx, look);
    const double next = (range + iono + tropo + extra_m) / kC;
    if (std::fabs(next - tau) < 1e-14) break;
    tau = next;
  }
  const double f = rtk::signal_frequency_hz(nav, sat, code);
  const double scale = std::pow(1575.42e6 / f, 2);
  const double common = range + kC * (dtr_s - m.sat.clock_bias_s) + isb_m + tropo + extra_m;
  m.code_m = common + rtk::satellite_code_bias_m(nav, sat, code) + iono * scale;
  m.phase_m = common - iono * scale;
  m.ok = true;
  return m;
}

struct Residuals {
  double code_m = 0.0, phase_m = 0.0, range_rate_mps = 0.0, analytic_rate_mps = 0.0;
  size_t count = 0;
};

// Compares every observation of an epoch with the model; `extra` from the truth (the NLOS
// draw is the only input the model cannot know).
// Multipath and noise (zero without noise) come from the truth; `check_doppler` off when the
// multipath rate is in the Doppler.
void check_epoch(const GnssSimEpoch& e, const GnssSimOptions& o, const Eigen::Vector3d& antenna,
                 const Eigen::Vector3d& velocity, double dtr, double drift, Residuals& res,
                 bool check_doppler = true) {
  const rtk::Navigation& nav = *scenario().nav;
  const double h = 0.005;  // not the simulator's 10 ms
  for (const auto& obs : e.epoch.observations) {
    const auto st = std::find_if(e.truth.satellites.begin(), e.truth.satellites.end(),
                                 [&](const auto& s) { return s.sat == obs.sat; });
    ASSERT_NE(st, e.truth.satellites.end());
    const auto sig = std::find_if(st->signals.begin(), st->signals.end(),
                                  [&](const auto& s) { return s.code == obs.code; });
    ASSERT_NE(sig, st->signals.end());
    const double extra = st->nlos_extra_path_m;
    const double isb = isb_of(o, obs.sat.system);
    const Modelled m = model(nav, obs.sat, obs.code, e.epoch.t, -dtr, antenna, velocity, dtr, isb,
                             extra, e.epoch.t);
    ASSERT_TRUE(m.ok);
    const double lambda = kC / obs.frequency_hz;
    EXPECT_DOUBLE_EQ(obs.frequency_hz, rtk::signal_frequency_hz(nav, obs.sat, obs.code));
    EXPECT_EQ(sig->ambiguity_cycles, std::round(sig->ambiguity_cycles));
    const double dp = obs.pseudorange_m - m.code_m - sig->code_multipath_m - sig->code_noise_m;
    const double dl = (obs.carrier_phase_cycles - sig->ambiguity_cycles) * lambda - m.phase_m -
                      sig->phase_multipath_m - sig->phase_noise_m;

    // Doppler: the derivative of the modelled phase, and RTKLIB's range-rate model.
    const Modelled before =
        model(nav, obs.sat, obs.code, e.epoch.t, -h - (dtr - drift * h), antenna, velocity,
              dtr - drift * h, isb, extra, e.epoch.t.add_seconds(-h));
    const Modelled after = model(nav, obs.sat, obs.code, e.epoch.t, h - (dtr + drift * h), antenna,
                                 velocity, dtr + drift * h, isb, extra, e.epoch.t.add_seconds(h));
    const double rate = (after.phase_m - before.phase_m) / (2 * h);
    const double dd = -lambda * obs.doppler_hz - rate;
    Eigen::Vector3d los;
    rtk::geometric_range_m(m.sat.position_ecef, m.rx, &los);
    const Eigen::Vector3d& rs = m.sat.position_ecef;
    const Eigen::Vector3d vs = m.sat.velocity_ecef;
    const double analytic = los.dot(vs - velocity) +
                            rtk::kEarthRotationRate / kC *
                                (vs.y() * m.rx.x() + rs.y() * velocity.x() - vs.x() * m.rx.y() -
                                 rs.x() * velocity.y()) +
                            kC * (drift - m.sat.clock_drift_sps);
    const double da = -lambda * obs.doppler_hz - analytic;

    const std::string id = obs.sat.to_string() + obs.code_string();
    EXPECT_LT(std::fabs(dp), 1e-3) << id;
    EXPECT_LT(std::fabs(dl), 1e-3) << id;
    if (check_doppler) {
      EXPECT_LT(std::fabs(dd), 1e-3) << id;
      EXPECT_LT(std::fabs(da), 0.05) << id;  // atmosphere rates, light-time factor
    }
    res.code_m = std::max(res.code_m, std::fabs(dp));
    res.phase_m = std::max(res.phase_m, std::fabs(dl));
    res.range_rate_mps = std::max(res.range_rate_mps, std::fabs(dd));
    res.analytic_rate_mps = std::max(res.analytic_rate_mps, std::fabs(da));
    ++res.count;
  }
}

// ---- constellation ----

TEST(GnssConstellation, RealisticHealthyAndRinexRepresentable) {
  const Scenario s(5 * 3600.0);  // longer than a GPS fit interval
  std::map<GnssSystem, std::set<int>> prns;
  std::map<int, std::vector<Time>> gps_toes;
  for (const auto& k : s.constellation.kepler) {
    prns[k.sat.system].insert(k.sat.prn);
    EXPECT_EQ(k.health, 0);
    EXPECT_GE(k.e, 0.001);
    EXPECT_LE(k.e, 0.01);
    EXPECT_GE(std::fabs(k.af0), 0.9e-5);
    EXPECT_LE(std::fabs(k.af0), 1.1e-4);
    EXPECT_LE(std::fabs(k.af1), 3e-12);
    EXPECT_LE(std::fabs(k.tgd0), 1e-8);
    for (double v : {k.e, k.i0, k.OMG0, k.M0, k.omg, k.delta_n, k.OMG_dot, k.af0, k.af1, k.crc})
      EXPECT_EQ(rtk::rinex_nav_value(v), v) << k.sat.to_string();
    EXPECT_EQ(rtk::rinex_nav_value(std::sqrt(k.A)), std::sqrt(k.A));
    const double a_km = k.A / 1e3;
    switch (k.sat.system) {
      case GnssSystem::gps:
        EXPECT_NEAR(a_km, 26559.7, 5.0);
        EXPECT_NEAR(k.i0 * 180 / kPi, 55.0, 1.0);
        gps_toes[k.sat.prn].push_back(k.toe);
        break;
      case GnssSystem::galileo:
        EXPECT_NEAR(a_km, 29599.8, 5.0);
        EXPECT_NEAR(k.i0 * 180 / kPi, 56.0, 1.0);
        EXPECT_EQ(k.code, 517);
        break;
      case GnssSystem::beidou:
        EXPECT_NEAR(a_km, 27906.1, 5.0);
        EXPECT_NEAR(k.i0 * 180 / kPi, 55.0, 1.0);
        EXPECT_GE(k.sat.prn, 19);  // MEO only
        break;
      default:
        ADD_FAILURE() << k.sat.to_string();
    }
  }
  EXPECT_EQ(prns[GnssSystem::gps].size(), 30u);
  EXPECT_EQ(prns[GnssSystem::galileo].size(), 24u);
  EXPECT_EQ(prns[GnssSystem::beidou].size(), 24u);
  // GPS: a record every 2 h across the 5 h (plus margins).
  for (const auto& [prn, toes] : gps_toes) {
    ASSERT_GE(toes.size(), 4u) << prn;
    for (size_t i = 1; i < toes.size(); ++i) EXPECT_EQ(diff_seconds(toes[i], toes[i - 1]), 7200.0);
    EXPECT_LE(toes.front(), s.start);
    EXPECT_GE(toes.back(), s.start.add_seconds(5 * 3600.0));
  }
  std::set<int> glonass_slots;
  for (const auto& g : s.constellation.glonass) {
    glonass_slots.insert(g.sat.prn);
    EXPECT_GE(g.frequency_channel, -7);
    EXPECT_LE(g.frequency_channel, 6);
    EXPECT_NEAR(g.position.norm(), 25508e3, 150e3);
    EXPECT_EQ(g.acceleration, Eigen::Vector3d::Zero());
    // toe at hh:15 / hh:45 UTC.
    const std::int64_t utc_s = g.toe.to_utc_ns() / Time::kNsPerSecond;
    EXPECT_EQ(utc_s % 1800, 900) << g.sat.to_string();
  }
  EXPECT_EQ(glonass_slots.size(), 24u);

  // Same seed, same constellation; another seed, another.
  const auto again = generate_constellation(s.constellation_options);
  ASSERT_EQ(again.kepler.size(), s.constellation.kepler.size());
  EXPECT_EQ(again.kepler[7].M0, s.constellation.kepler[7].M0);
  auto other_options = s.constellation_options;
  other_options.seed = 2;
  EXPECT_NE(generate_constellation(other_options).kepler[7].M0, s.constellation.kepler[7].M0);
}

TEST(GnssConstellation, ContinuousAcrossRecords) {
  const Scenario s(3 * 3600.0);
  // Consecutive records describe one orbit: the state from either side of a switch agrees.
  double worst = 0.0;
  for (const SatelliteId sat : rtk::satellites_in(*s.nav)) {
    for (double t = 0.0; t <= 3 * 3600.0; t += 5.0) {
      const Time at = s.start.add_seconds(t);
      const auto a = rtk::satellite_state(*s.nav, sat, at, at.add_seconds(-450.0));
      const auto b = rtk::satellite_state(*s.nav, sat, at, at.add_seconds(450.0));
      if (!a || !b) continue;
      worst = std::max(worst, (a->position_ecef - b->position_ecef).norm() +
                                  kC * std::fabs(a->clock_bias_s - b->clock_bias_s));
    }
  }
  EXPECT_LT(worst, 5e-3);
  std::printf("largest orbit+clock change at a record switch: %.3g m\n", worst);
}

TEST(GnssConstellation, RejectsBadOptions) {
  GnssConstellationOptions o;
  o.systems = {"G", "X"};
  EXPECT_THROW(generate_constellation(o), Error);
  o.systems = {"G"};
  o.epoch = "yesterday";
  EXPECT_THROW(generate_constellation(o), Error);
  o.epoch = "2024-06-01T00:00:00Z";
  o.duration_s = 0.0;
  EXPECT_THROW(generate_constellation(o), Error);
  EXPECT_EQ(constellation_epoch(GnssConstellationOptions{}),
            Time::from_utc_calendar(2024, 6, 1, 0, 0, 0));
}

// ---- observables ----

TEST(GnssSimulator, NoiseFreeObservablesMatchIndependentModel) {
  const Scenario& s = scenario();
  const GnssSimOptions o = noise_free();
  Residuals res;
  // A static antenna and one driving at 20 m/s.
  for (const Eigen::Vector3d& velocity :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12.0, -14.0, 7.0)}) {
    GnssSimulator simulator(o, s.nav);
    for (int i = 0; i < 40; ++i) {
      const double t = i * 3.0 + (i % 2) * 0.1;  // spread over 2 minutes
      const Time tag = s.start.add_seconds(t);
      const Eigen::Vector3d antenna = nagoya() + velocity * t;
      const GnssSimEpoch e = simulator.simulate(tag, antenna, velocity);
      // Noise-free clock: bias + drift * t exactly.
      const double dtr = o.clock_initial_bias_s + o.clock_initial_drift_sps * t;
      EXPECT_NEAR(e.truth.receiver_clock_bias_s, dtr, 1e-15);
      EXPECT_EQ(e.truth.receiver_clock_drift_sps, o.clock_initial_drift_sps);
      EXPECT_GE(e.epoch.observations.size(), 40u);
      check_epoch(e, o, antenna, velocity, dtr, o.clock_initial_drift_sps, res);
    }
  }
  std::printf(
      "noise-free residuals over %zu observations: code %.2g m, phase %.2g m, "
      "Doppler range rate %.2g m/s (RTKLIB resdop model: %.2g m/s)\n",
      res.count, res.code_m, res.phase_m, res.range_rate_mps, res.analytic_rate_mps);
}

TEST(GnssSimulator, OpenSkySignalsAndTruth) {
  const Scenario& s = scenario();
  GnssSimulator simulator(GnssSimOptions{}, s.nav);
  const GnssSimEpoch e = simulator.simulate(s.start, nagoya(), Eigen::Vector3d::Zero());
  std::map<GnssSystem, int> per_system;
  for (const auto& st : e.truth.satellites) {
    if (st.received) ++per_system[st.sat.system];
    EXPECT_FALSE(st.blocked);
    EXPECT_GT(st.geometric_range_m, 1.9e7);
    EXPECT_GT(st.iono_l1_model_m, 0.0);
    EXPECT_GT(st.tropo_model_m, 2.0);
  }
  for (const GnssSystem sys :
       {GnssSystem::gps, GnssSystem::glonass, GnssSystem::galileo, GnssSystem::beidou}) {
    EXPECT_GE(per_system[sys], 4) << system_letter(sys);
  }
  std::set<std::string> codes;
  for (const auto& o : e.epoch.observations) {
    codes.insert(std::string(1, system_letter(o.sat.system)) + o.code_string());
    EXPECT_TRUE(std::isfinite(o.pseudorange_m) && std::isfinite(o.carrier_phase_cycles) &&
                std::isfinite(o.doppler_hz) && std::isfinite(o.cn0_dbhz));
    EXPECT_GE(o.pseudorange_std_m, 0.3);
    EXPECT_LE(o.pseudorange_std_m, 3.0);
    EXPECT_GE(o.cn0_dbhz, 25.0);
    EXPECT_LE(o.cn0_dbhz, 55.0);
    EXPECT_EQ(o.lli, kLliSlip);  // every track starts here
  }
  EXPECT_EQ(codes, (std::set<std::string>{"G1C", "G2L", "R1C", "R2C", "E1C", "E7Q", "C2I", "C7I"}));
}

TEST(GnssSimulator, BlockedSatellitesAreLostOrNlos) {
  const Scenario& s = scenario();
  // The world blocks everything south of the antenna.
  const VisibilityFunction south_blocked = [](const Eigen::Vector3d& rx,
                                              const Eigen::Vector3d& sat) {
    const rtk::AzEl look = rtk::azimuth_elevation(rx, sat);
    LineOfSight los;
    los.blocked = look.azimuth_rad > kPi / 2 && look.azimuth_rad < 3 * kPi / 2;
    return los;
  };
  for (const double p : {0.0, 1.0}) {
    GnssSimOptions o = noise_free();
    o.nlos_probability = p;
    GnssSimulator simulator(o, s.nav);
    GnssSimulator open_sky(o, s.nav);
    size_t blocked = 0;
    Residuals res;
    for (int i = 0; i < 5; ++i) {
      const Time tag = s.start.add_seconds(i * 0.1);
      const GnssSimEpoch e =
          simulator.simulate(tag, nagoya(), Eigen::Vector3d::Zero(), south_blocked);
      const GnssSimEpoch clear = open_sky.simulate(tag, nagoya(), Eigen::Vector3d::Zero());
      for (const auto& st : e.truth.satellites) {
        const bool has_obs = std::any_of(e.epoch.observations.begin(), e.epoch.observations.end(),
                                         [&](const auto& x) { return x.sat == st.sat; });
        EXPECT_EQ(has_obs, st.received);
        if (!st.blocked) continue;
        ++blocked;
        if (p == 0.0) {
          EXPECT_FALSE(st.received) << st.sat.to_string();
        } else {
          EXPECT_TRUE(st.received && st.nlos) << st.sat.to_string();
          EXPECT_GE(st.nlos_extra_path_m, 5.0);
          EXPECT_LE(st.nlos_extra_path_m, 150.0);
          // Same satellite in open sky: longer code and phase by the extra path, weaker signal.
          for (const auto& obs : e.epoch.observations) {
            if (obs.sat != st.sat) continue;
            const auto c =
                std::find_if(clear.epoch.observations.begin(), clear.epoch.observations.end(),
                             [&](const auto& x) { return x.sat == obs.sat && x.code == obs.code; });
            ASSERT_NE(c, clear.epoch.observations.end());
            EXPECT_NEAR(obs.pseudorange_m - c->pseudorange_m, st.nlos_extra_path_m, 2e-3);
            EXPECT_NEAR(obs.cn0_dbhz, c->cn0_dbhz - o.nlos_cn0_penalty_db, 1e-3);
          }
        }
      }
      const double dtr = o.clock_initial_bias_s + o.clock_initial_drift_sps * i * 0.1;
      check_epoch(e, o, nagoya(), Eigen::Vector3d::Zero(), dtr, o.clock_initial_drift_sps, res);
    }
    EXPECT_GT(blocked, 20u);
  }
}

TEST(GnssSimulator, ElevationMask) {
  const Scenario& s = scenario();
  GnssSimOptions o;
  o.elevation_mask_deg = 30.0;
  GnssSimulator simulator(o, s.nav);
  const GnssSimEpoch e = simulator.simulate(s.start, nagoya(), Eigen::Vector3d::Zero());
  size_t below = 0;
  for (const auto& st : e.truth.satellites) {
    const bool above = st.elevation_rad >= 30.0 * kPi / 180.0;
    EXPECT_EQ(st.above_mask, above);
    EXPECT_EQ(st.received, above) << st.sat.to_string();
    below += !above;
  }
  EXPECT_GT(below, 5u);
  for (const auto& obs : e.epoch.observations) {
    const auto st = std::find_if(e.truth.satellites.begin(), e.truth.satellites.end(),
                                 [&](const auto& x) { return x.sat == obs.sat; });
    EXPECT_GE(st->elevation_rad, 30.0 * kPi / 180.0);
  }
}

TEST(GnssSimulator, MultipathNearWalls) {
  const Scenario& s = scenario();
  GnssSimOptions o;  // noise on, but only multipath left
  o.code_sigma_min_m = o.code_sigma_max_m = 0.0;
  o.phase_sigma_min_m = o.phase_sigma_max_m = 0.0;
  o.doppler_sigma_min_hz = o.doppler_sigma_max_hz = 0.0;
  o.cn0_sigma_db = o.iono_residual_fraction = o.tropo_residual_zenith_m = 0.0;
  o.clock_bias_noise_s_per_sqrt_s = o.clock_drift_noise_sps_per_sqrt_s = 0.0;
  o.clock_jumps = false;
  o.cycle_slip_rate_per_hour = 0.0;
  for (const double wall : {3.0, 100.0}) {
    const VisibilityFunction near_wall = [wall](const Eigen::Vector3d&, const Eigen::Vector3d&) {
      LineOfSight los;
      los.wall_distance_m = wall;
      return los;
    };
    GnssSimulator simulator(o, s.nav);
    Residuals res;
    double largest_code = 0.0, largest_phase = 0.0;
    for (int i = 0; i < 30; ++i) {
      const double t = i * 2.0;
      const auto e =
          simulator.simulate(s.start.add_seconds(t), nagoya(), Eigen::Vector3d::Zero(), near_wall);
      for (const auto& st : e.truth.satellites) {
        if (st.above_mask) {
          EXPECT_EQ(st.wall_distance_m, wall);
        }
        for (const auto& sig : st.signals) {
          largest_code = std::max(largest_code, std::fabs(sig.code_multipath_m));
          largest_phase = std::max(largest_phase, std::fabs(sig.phase_multipath_m));
        }
      }
      const double dtr = o.clock_initial_bias_s + o.clock_initial_drift_sps * t;
      check_epoch(e, o, nagoya(), Eigen::Vector3d::Zero(), dtr, o.clock_initial_drift_sps, res,
                  false);
    }
    if (wall < o.multipath_max_distance_m) {
      const double attenuation = std::exp(-wall / o.multipath_decay_m);
      EXPECT_LE(largest_code, o.multipath_code_amplitude_m * attenuation + 1e-12);
      EXPECT_GT(largest_code, 0.5 * o.multipath_code_amplitude_m * attenuation);
      EXPECT_LE(largest_phase, o.multipath_phase_amplitude_m * attenuation + 1e-12);
      EXPECT_GT(largest_phase, 0.5 * o.multipath_phase_amplitude_m * attenuation);
    } else {
      EXPECT_EQ(largest_code, 0.0);
      EXPECT_EQ(largest_phase, 0.0);
    }
  }
}

TEST(GnssSimulator, CycleSlipsWithAndWithoutLli) {
  const Scenario& s = scenario();
  GnssSimOptions o = noise_free();
  o.cycle_slip_rate_per_hour = 3600.0;  // 0.1 per signal and epoch at 10 Hz
  GnssSimulator simulator(o, s.nav);
  std::map<std::pair<int, std::string>, double> previous;  // (sat, code) -> N
  size_t flagged = 0, silent = 0;
  Residuals res;
  for (int i = 0; i < 60; ++i) {
    const double t = i * 0.1;
    const GnssSimEpoch e =
        simulator.simulate(s.start.add_seconds(t), nagoya(), Eigen::Vector3d::Zero());
    for (const auto& st : e.truth.satellites) {
      for (const auto& sig : st.signals) {
        const auto key = std::make_pair(static_cast<int>(st.sat.system) * 100 + st.sat.prn,
                                        std::string(sig.code.begin(), sig.code.end()));
        const auto obs =
            std::find_if(e.epoch.observations.begin(), e.epoch.observations.end(),
                         [&](const auto& x) { return x.sat == st.sat && x.code == sig.code; });
        ASSERT_NE(obs, e.epoch.observations.end());
        const auto prev = previous.find(key);
        if (sig.new_track) {
          EXPECT_EQ(obs->lli, kLliSlip);
        } else {
          ASSERT_NE(prev, previous.end());
          const double jump = sig.ambiguity_cycles - prev->second;
          if (sig.slipped) {
            EXPECT_NE(jump, 0.0);
            EXPECT_LE(std::fabs(jump), 20.0);
            EXPECT_EQ(obs->lli, sig.slip_flagged ? kLliSlip : 0);
            (sig.slip_flagged ? flagged : silent)++;
          } else {
            EXPECT_EQ(jump, 0.0);
            EXPECT_EQ(obs->lli, 0);
          }
        }
        previous[key] = sig.ambiguity_cycles;
      }
    }
    // The phase still equals the model plus the (slipped) ambiguity.
    const double dtr = o.clock_initial_bias_s + o.clock_initial_drift_sps * t;
    check_epoch(e, o, nagoya(), Eigen::Vector3d::Zero(), dtr, o.clock_initial_drift_sps, res);
  }
  EXPECT_GT(flagged, 50u);
  EXPECT_GT(silent, 20u);
  EXPECT_NEAR(static_cast<double>(flagged) / (flagged + silent), 0.7, 0.1);
}

TEST(GnssSimulator, MillisecondClockJumpsMoveCodeAndPhase) {
  const Scenario& s = scenario();
  GnssSimOptions o = noise_free();
  o.clock_jumps = true;
  o.clock_jump_rate_per_hour = 3600.0 * 3;  // ~0.3 per epoch
  GnssSimulator simulator(o, s.nav);
  GnssSimEpoch previous;
  int jumps = 0;
  Residuals res;
  for (int i = 0; i < 30; ++i) {
    const GnssSimEpoch e =
        simulator.simulate(s.start.add_seconds(i * 0.1), nagoya(), Eigen::Vector3d::Zero());
    check_epoch(e, o, nagoya(), Eigen::Vector3d::Zero(), e.truth.receiver_clock_bias_s,
                e.truth.receiver_clock_drift_sps, res);
    EXPECT_LE(std::fabs(e.truth.receiver_clock_bias_s), 1e-3);
    if (i > 0) {
      const double dbias = e.truth.receiver_clock_bias_s - previous.truth.receiver_clock_bias_s;
      if (e.truth.clock_jumped) {
        ++jumps;
        EXPECT_NEAR(std::fabs(dbias), 1e-3, 1e-7);
      } else {
        EXPECT_LT(std::fabs(dbias), 1e-7);
      }
      for (const auto& obs : e.epoch.observations) {
        const auto p =
            std::find_if(previous.epoch.observations.begin(), previous.epoch.observations.end(),
                         [&](const auto& x) { return x.sat == obs.sat && x.code == obs.code; });
        if (p == previous.epoch.observations.end()) continue;
        const double lambda = kC / obs.frequency_hz;
        const double dcode = obs.pseudorange_m - p->pseudorange_m;
        const double dphase = (obs.carrier_phase_cycles - p->carrier_phase_cycles) * lambda;
        // Code and phase jump together by c * 1 ms (u-blox); Doppler does not jump.
        EXPECT_LT(std::fabs(dcode - kC * dbias), 1.5e3 * 0.1 + 1.0);  // geometry over 0.1 s + 1 ms
        EXPECT_LT(std::fabs(dphase - dcode), 0.01);
        EXPECT_LT(std::fabs(obs.doppler_hz - p->doppler_hz), 1.0);
        EXPECT_EQ(obs.lli, 0);
      }
    }
    previous = e;
  }
  EXPECT_GE(jumps, 3);
}

TEST(GnssSimulator, NoiseHasTheConfiguredSize) {
  const Scenario& s = scenario();
  GnssSimOptions o;
  o.clock_jumps = false;
  o.cycle_slip_rate_per_hour = 0.0;
  GnssSimulator simulator(o, s.nav);
  double sum2_code = 0.0, sum2_phase = 0.0;
  size_t n = 0;
  for (int i = 0; i < 20; ++i) {
    const GnssSimEpoch e =
        simulator.simulate(s.start.add_seconds(i * 0.1), nagoya(), Eigen::Vector3d::Zero());
    for (const auto& st : e.truth.satellites) {
      for (const auto& sig : st.signals) {
        EXPECT_NEAR(std::fabs(st.iono_l1_m - st.iono_l1_model_m), 0.0,
                    1.0 * st.iono_l1_model_m + 1e-9);
        EXPECT_LT(std::fabs(st.tropo_m - st.tropo_model_m), 0.6);
        sum2_code += sig.code_noise_m * sig.code_noise_m;
        sum2_phase += sig.phase_noise_m * sig.phase_noise_m;
        ++n;
      }
    }
  }
  const double rms_code = std::sqrt(sum2_code / n), rms_phase = std::sqrt(sum2_phase / n);
  EXPECT_GT(rms_code, 0.3);
  EXPECT_LT(rms_code, 3.0);
  EXPECT_GT(rms_phase, 0.0015);
  EXPECT_LT(rms_phase, 0.0035);
}

TEST(GnssSimulator, DeterministicForASeed) {
  const Scenario& s = scenario();
  GnssSimOptions o;
  o.cycle_slip_rate_per_hour = 100.0;
  const VisibilityFunction half_blocked = [](const Eigen::Vector3d& rx,
                                             const Eigen::Vector3d& sat) {
    LineOfSight los;
    los.blocked = rtk::azimuth_elevation(rx, sat).azimuth_rad < kPi;
    los.wall_distance_m = 8.0;
    return los;
  };
  auto run = [&](long long seed) {
    GnssSimOptions options = o;
    options.seed = seed;
    GnssSimulator simulator(options, s.nav);
    std::vector<double> values;
    for (int i = 0; i < 10; ++i) {
      const auto e = simulator.simulate(s.start.add_seconds(i * 0.1), nagoya(),
                                        Eigen::Vector3d(1, 2, 3), half_blocked);
      for (const auto& obs : e.epoch.observations) {
        values.insert(values.end(), {obs.pseudorange_m, obs.carrier_phase_cycles, obs.doppler_hz,
                                     obs.cn0_dbhz, static_cast<double>(obs.lli)});
      }
    }
    return values;
  };
  const auto a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(GnssSimulator, OptionsBindAndValidate) {
  const Config config = Config::from_string(
      "gnss:\n  rate_hz: 20\n  systems: [G, E]\n  enable_noise: false\n  nlos_probability: 0.25\n",
      "sim.yaml");
  const auto o = config.get<GnssSimOptions>("gnss");
  EXPECT_EQ(o.rate_hz, 20);
  EXPECT_EQ(o.systems, (std::vector<std::string>{"G", "E"}));
  EXPECT_FALSE(o.enable_noise);
  EXPECT_DOUBLE_EQ(o.nlos_probability, 0.25);
  EXPECT_DOUBLE_EQ(o.iono_residual_fraction, 0.3);
  GnssSimulator simulator(o, scenario().nav);
  EXPECT_DOUBLE_EQ(simulator.interval_s(), 0.05);
  const auto e = simulator.simulate(scenario().start, nagoya(), Eigen::Vector3d::Zero());
  for (const auto& obs : e.epoch.observations) {
    EXPECT_TRUE(obs.sat.system == GnssSystem::gps || obs.sat.system == GnssSystem::galileo);
  }
  EXPECT_THROW(Config::from_string("gnss:\n  rate: 5\n", "sim.yaml").get<GnssSimOptions>("gnss"),
               Error);

  ConfigWriter writer;
  GnssSimOptions defaults;
  writer.add("gnss", defaults);
  EXPECT_NE(writer.yaml().find("cycle_slip_flagged_fraction: 0.7"), std::string::npos);

  auto bad = [](auto change) {
    GnssSimOptions b;
    change(b);
    return b;
  };
  EXPECT_THROW(GnssSimulator(bad([](auto& b) { b.rate_hz = 25; }), scenario().nav), Error);
  EXPECT_THROW(GnssSimulator(bad([](auto& b) { b.systems = {"J"}; }), scenario().nav), Error);
  EXPECT_THROW(GnssSimulator(bad([](auto& b) { b.code_sigma_min_m = 5.0; }), scenario().nav),
               Error);
  EXPECT_THROW(GnssSimulator(bad([](auto& b) { b.nlos_probability = 1.5; }), scenario().nav),
               Error);
  GnssSimulator ok(GnssSimOptions{}, scenario().nav);
  ok.simulate(scenario().start.add_seconds(1.0), nagoya(), Eigen::Vector3d::Zero());
  EXPECT_THROW(ok.simulate(scenario().start, nagoya(), Eigen::Vector3d::Zero()), Error);
}

// ---- RINEX files through rnx2rtkp ----

struct SppResult {
  size_t solutions = 0;
  double max_error_m = 0.0, rms_error_m = 0.0;
};

SppResult run_rnx2rtkp(const std::string& dir, const GnssSimOptions& options, double seconds) {
  const Scenario& s = scenario();
  GnssSimulator simulator(options, s.nav);
  rtk::ObservationFile file;
  file.station.marker_name = "LIVGO-SIM";
  file.station.receiver_type = "u-blox ZED-F9P (simulated)";
  file.station.antenna_type = "ANN-MB-00";
  file.station.approx_position_ecef = nagoya();
  const int epochs = static_cast<int>(seconds * options.rate_hz);
  for (int i = 0; i < epochs; ++i) {
    const Time t = s.start.add_ns(i * 1'000'000'000LL / options.rate_hz);
    file.epochs.push_back(simulator.simulate(t, nagoya(), Eigen::Vector3d::Zero()).epoch);
  }
  const std::string obs = dir + "/gnss.obs", nav = dir + "/gnss.nav", pos = dir + "/out.pos",
                    conf = dir + "/spp.conf";
  rtk::write_rinex_obs(obs, file);
  rtk::write_rinex_nav(nav, *s.nav);
  // rnx2rtkp's defaults leave the ionosphere and troposphere uncorrected: ask for the
  // broadcast models (DESIGN.md, RTKLIB notes).
  std::ofstream(conf) << "pos1-ionoopt =brdc\npos1-tropopt =saas\npos1-elmask =10\n";
  const std::string command = "/usr/bin/rnx2rtkp -p 0 -sys G,R,E,C -k " + conf + " -o " + pos +
                              " " + obs + " " + nav + " > " + dir + "/rnx2rtkp.log 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;

  SppResult r;
  std::ifstream in(pos);
  std::string line;
  double sum2 = 0.0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream fields(line);
    std::string date, time;
    double lat = 0, lon = 0, h = 0;
    if (!(fields >> date >> time >> lat >> lon >> h)) continue;
    const double error = (geo::geodetic_to_ecef({lat, lon, h}) - nagoya()).norm();
    r.max_error_m = std::max(r.max_error_m, error);
    sum2 += error * error;
    ++r.solutions;
  }
  if (r.solutions > 0) r.rms_error_m = std::sqrt(sum2 / r.solutions);
  return r;
}

TEST(GnssSimulator, Rnx2rtkpSppFromWrittenRinexWithin5m) {
  if (!std::filesystem::exists("/usr/bin/rnx2rtkp")) {
    GTEST_SKIP() << "/usr/bin/rnx2rtkp not installed (Debian package rtklib)";
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("livgo_gnss_spp_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  GnssSimOptions options;  // realistic: noise, residual atmosphere, clock walk
  options.clock_jumps = false;
  const SppResult noisy = run_rnx2rtkp(dir.string(), options, 120.0);
  EXPECT_EQ(noisy.solutions, 1200u);
  EXPECT_LT(noisy.max_error_m, 5.0);
  // Noise-free: RTKLIB's own models must give back the truth almost exactly.
  const SppResult clean = run_rnx2rtkp(dir.string(), noise_free(), 10.0);
  EXPECT_EQ(clean.solutions, 100u);
  EXPECT_LT(clean.max_error_m, 0.05);
  std::printf(
      "rnx2rtkp SPP, 2 min static open sky at 10 Hz: %zu solutions, 3D error RMS %.2f m, "
      "max %.2f m; noise-free: max %.4f m\n",
      noisy.solutions, noisy.rms_error_m, noisy.max_error_m, clean.max_error_m);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace livgo::sim
