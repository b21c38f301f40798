// Single point positioning with RAIM: on observations generated from the models (the
// simulator's constellation, a fabricated receiver), where SPP must recover the receiver to
// millimetres and RAIM must exclude injected faults; and on the shared real recordings
// (GEONET 0759, Septentrio static rover) against their surveyed positions, with the Doppler
// velocity and the TDCP displacement of a static antenna (truth zero).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <map>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/navigation.hpp"
#include "estimator/gnss/integrity.hpp"
#include "estimator/gnss/measurement_models.hpp"
#include "estimator/gnss/satellite_geometry.hpp"
#include "estimator/gnss/spp.hpp"
#include "sim/gnss_constellation.hpp"
#include "sim/gnss_simulator.hpp"
#include "tests/estimator/gnss_test_support.hpp"
#include "tests/test_data.hpp"

namespace livgo::gnss {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---------------------------------------------------------------------------------------
// Synthetic epochs

struct Scene {
  std::shared_ptr<rtk::Navigation> nav;
  Time t;
  Eigen::Vector3d receiver;
  Eigen::Vector3d velocity{1.2, -0.4, 0.3};
  ClockBiases clock;  // c dt_r per system: GPS plus inter-system biases
  double drift_mps = 45.0;

  Scene() {
    sim::GnssConstellationOptions options;
    options.duration_s = 7200.0;
    const sim::GnssConstellation c = sim::generate_constellation(options);
    nav = std::make_shared<rtk::Navigation>(rtk::make_navigation(c.kepler, c.glonass, c.klobuchar));
    t = sim::constellation_epoch(options).add_seconds(1800.0);
    receiver = geo::geodetic_to_ecef(geo::Geodetic{35.1347, 136.9776, 104.86});
    clock << 75000.0, 75000.0 - 12.0, 75000.0 + 4.0, 75000.0 + 25.0;
  }
};

// One satellite's observations, generated with the models SPP inverts: the light time is
// iterated so that the transmission time SPP derives from the pseudorange is the one used.
struct Generated {
  std::vector<GnssObservation> observations;
  double elevation_rad = 0.0;
};

std::optional<Generated> generate(const Scene& s, SatelliteId sat) {
  const std::optional<ClockSystem> clock = clock_system_of(sat.system);
  if (!clock) return std::nullopt;
  const rtk::KlobucharParameters klobuchar = rtk::klobuchar_parameters(*s.nav);
  const auto codes = sim::simulated_signals(sat.system);  // the simulator's bands
  double p1 = 2.2e7;
  std::optional<SatelliteAtTransmission> state;
  std::optional<LineOfSight> los;
  AtmosphereDelays atmosphere;
  for (int i = 0; i < 4; ++i) {
    state = satellite_at_transmission(*s.nav, sat, s.t, p1);
    if (!state) return std::nullopt;
    los = line_of_sight(state->state.position_ecef, s.receiver);
    if (!los || los->look.elevation_rad < 0.0) return std::nullopt;
    atmosphere = atmosphere_delays(klobuchar, s.t, s.receiver, los->look, AtmosphereOptions{});
    GnssObservation o;
    o.sat = sat;
    o.code = codes[0];
    o.pseudorange_m = p1;
    o.frequency_hz = rtk::signal_frequency_hz(*s.nav, sat, codes[0]);
    const std::optional<CodeMeasurement> code = code_measurement(o, *s.nav);
    if (!code) return std::nullopt;
    p1 = predict_pseudorange(*make_pseudorange_term(*code, *state, atmosphere, 1.0), s.receiver,
                             s.clock);
  }
  Generated out;
  out.elevation_rad = los->look.elevation_rad;
  for (const auto& code : codes) {
    GnssObservation o;
    o.sat = sat;
    o.code = code;
    o.frequency_hz = rtk::signal_frequency_hz(*s.nav, sat, code);
    o.pseudorange_m = 1.0;  // replaced below
    o.cn0_dbhz = 45.0;
    const std::optional<CodeMeasurement> c = code_measurement(o, *s.nav);
    if (!c) return std::nullopt;
    o.pseudorange_m = predict_pseudorange(*make_pseudorange_term(*c, *state, atmosphere, 1.0),
                                          s.receiver, s.clock);
    o.doppler_hz = 0.0;  // a placeholder: the term only needs the satellite state here
    const std::optional<DopplerTerm> d = make_doppler_term(o, *state, 1.0);
    o.doppler_hz = -predict_range_rate(*d, s.receiver, s.velocity, s.drift_mps) / o.wavelength_m();
    o.carrier_phase_cycles = o.pseudorange_m / o.wavelength_m();
    out.observations.push_back(o);
  }
  return out;
}

GnssEpoch synthesize(const Scene& s, double min_elevation_deg,
                     const std::vector<GnssSystem>& systems = {GnssSystem::gps, GnssSystem::glonass,
                                                               GnssSystem::galileo,
                                                               GnssSystem::beidou}) {
  GnssEpoch epoch;
  epoch.t = s.t;
  for (const SatelliteId sat : rtk::satellites_in(*s.nav)) {
    if (std::find(systems.begin(), systems.end(), sat.system) == systems.end()) continue;
    const std::optional<Generated> g = generate(s, sat);
    if (!g || g->elevation_rad < min_elevation_deg * kDeg) continue;
    epoch.observations.insert(epoch.observations.end(), g->observations.begin(),
                              g->observations.end());
  }
  return epoch;
}

void add_to_code(GnssEpoch& epoch, SatelliteId sat, double meters) {
  for (GnssObservation& o : epoch.observations) {
    if (o.sat == sat) o.pseudorange_m += meters;
  }
}

// Distinct satellites of an epoch, in order.
std::vector<SatelliteId> satellites_of(const GnssEpoch& epoch) {
  std::vector<SatelliteId> out;
  for (const GnssObservation& o : epoch.observations) {
    if (out.empty() || out.back() != o.sat) out.push_back(o.sat);
  }
  return out;
}

void expect_exact(const SppSolution& solution, const Scene& s) {
  ASSERT_TRUE(solution.valid()) << to_string(solution.status);
  EXPECT_LT((solution.position_ecef - s.receiver).norm(), 1e-3);
  for (int k = 0; k < kNumClockSystems; ++k) {
    if (solution.clock_estimated[static_cast<size_t>(k)]) {
      EXPECT_NEAR(solution.clock_bias_m[k], s.clock[k], 1e-3) << k;
    }
  }
}

TEST(GnssSpp, RecoversAFabricatedReceiverToMillimetres) {
  const Scene s;
  const GnssEpoch epoch = synthesize(s, 15.0);
  const SppSolution solution = solve_spp(epoch, *s.nav, SppOptions{});
  expect_exact(solution, s);
  EXPECT_EQ(solution.clock_estimated, (std::array<bool, 4>{true, true, true, true}));
  EXPECT_EQ(solution.num_used, static_cast<int>(satellites_of(epoch).size()));
  EXPECT_GE(solution.num_used, 20);
  EXPECT_GE(solution.used_per_system[static_cast<size_t>(GnssSystem::gps)], 4);
  EXPECT_GE(solution.used_per_system[static_cast<size_t>(GnssSystem::glonass)], 2);
  EXPECT_TRUE(solution.raim_excluded.empty());
  EXPECT_TRUE(solution.raim_test.passed);
  EXPECT_LT(solution.raim_test.statistic, 1e-6);
  EXPECT_GT(solution.dop.gdop, solution.dop.pdop);
  EXPECT_GT(solution.dop.pdop, solution.dop.hdop);
  EXPECT_LT(solution.dop.pdop, 3.0);
  ASSERT_TRUE(solution.has_velocity);
  EXPECT_LT((solution.velocity_ecef - s.velocity).norm(), 1e-4);
  EXPECT_NEAR(solution.clock_drift_mps, s.drift_mps, 1e-4);
  for (const SppSatellite& sat : solution.satellites) {
    EXPECT_EQ(sat.exclusion, Exclusion::none);
    EXPECT_LT(std::abs(sat.residual_m), 1e-3);
    EXPECT_TRUE(sat.doppler_used);
    EXPECT_GE(sat.elevation_rad, 15.0 * kDeg);
  }
  // Starting near the answer gives the same solution.
  const SppSolution warm = solve_spp(epoch, *s.nav, SppOptions{},
                                     Eigen::Vector3d(s.receiver + Eigen::Vector3d(300, -200, 100)));
  expect_exact(warm, s);
  EXPECT_LT(warm.iterations, solution.iterations);
}

TEST(GnssSpp, IonoFreeCombination) {
  const Scene s;
  const GnssEpoch epoch = synthesize(s, 15.0);
  SppOptions options;
  options.iono_free = true;
  const SppSolution solution = solve_spp(epoch, *s.nav, options);
  expect_exact(solution, s);
  for (const SppSatellite& sat : solution.satellites) EXPECT_TRUE(sat.code.iono_free);
}

// Each satellite's Doppler carries an ionosphere rate (+-5 mm/s on L1, scaled by (f_L1/f)^2 on
// the other bands, as a carrier's phase does): the one-signal velocity is off by millimetres per
// second, the iono-free one (spp.doppler_iono_free) recovers the truth.
TEST(GnssSpp, IonoFreeDopplerRemovesTheIonosphereRate) {
  const Scene s;
  GnssEpoch epoch = synthesize(s, 15.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> rate(-0.005, 0.005);
  std::map<SatelliteId, double> l1_rate;
  constexpr double kL1 = 1575.42e6;
  for (GnssObservation& o : epoch.observations) {
    if (!l1_rate.count(o.sat)) l1_rate[o.sat] = rate(rng);
    const double r = l1_rate[o.sat] * (kL1 / o.frequency_hz) * (kL1 / o.frequency_hz);
    o.doppler_hz -= r / o.wavelength_m();  // range rate = -lambda D
  }
  SppOptions single;
  const SppSolution one = solve_spp(epoch, *s.nav, single);
  SppOptions both;
  both.doppler_iono_free = true;
  const SppSolution two = solve_spp(epoch, *s.nav, both);
  ASSERT_TRUE(one.has_velocity && two.has_velocity);
  EXPECT_GT((one.velocity_ecef - s.velocity).norm(), 1e-3);
  EXPECT_LT((two.velocity_ecef - s.velocity).norm(), 1e-4);
  // The filter's Doppler rows take the same switch (gnss_filter.cpp); its positions are
  // unaffected here, the codes carry no error.
  EXPECT_LT((two.position_ecef - s.receiver).norm(), 1e-3);
}

TEST(GnssSpp, SingleSystemAndTooFewSatellites) {
  const Scene s;
  GnssEpoch epoch = synthesize(s, 15.0, {GnssSystem::gps});
  SppSolution solution = solve_spp(epoch, *s.nav, SppOptions{});
  expect_exact(solution, s);
  EXPECT_EQ(solution.clock_estimated, (std::array<bool, 4>{true, false, false, false}));
  // Keep three satellites: fewer than four unknowns.
  const std::vector<SatelliteId> sats = satellites_of(epoch);
  ASSERT_GE(sats.size(), 5u);
  std::vector<GnssObservation> kept;
  for (const GnssObservation& o : epoch.observations) {
    if (o.sat == sats[0] || o.sat == sats[1] || o.sat == sats[2]) kept.push_back(o);
  }
  epoch.observations = kept;
  solution = solve_spp(epoch, *s.nav, SppOptions{});
  EXPECT_EQ(solution.status, SppStatus::too_few_satellites);
  EXPECT_FALSE(solution.has_velocity);
}

TEST(GnssSpp, MasksAndUnsupportedSatellitesAreCountedPerReason) {
  const Scene s;
  GnssEpoch epoch = synthesize(s, 5.0);
  int below_15 = 0;
  std::vector<SatelliteId> sats = satellites_of(epoch);
  for (SatelliteId sat : sats) {
    const std::optional<Generated> g = generate(s, sat);
    if (g->elevation_rad < 15.0 * kDeg) ++below_15;
  }
  ASSERT_GT(below_15, 0);
  // Two satellites with weak signals, one SBAS, and Galileo switched off.
  int weak = 0;
  for (SatelliteId sat : sats) {
    if (sat.system != GnssSystem::gps || weak == 2) continue;
    const std::optional<Generated> g = generate(s, sat);
    if (g->elevation_rad < 20.0 * kDeg) continue;
    for (GnssObservation& o : epoch.observations) {
      if (o.sat == sat) o.cn0_dbhz = 30.0;
    }
    ++weak;
  }
  GnssObservation sbas = epoch.observations.front();
  sbas.sat = SatelliteId{GnssSystem::sbas, 20};
  epoch.observations.push_back(sbas);
  SppOptions options;
  options.systems = {"G", "R", "C"};
  const SppSolution solution = solve_spp(epoch, *s.nav, options);
  expect_exact(solution, s);
  int galileo = 0, galileo_low = 0;
  for (SatelliteId sat : sats) {
    if (sat.system != GnssSystem::galileo) continue;
    ++galileo;
    if (generate(s, sat)->elevation_rad < 15.0 * kDeg) ++galileo_low;
  }
  EXPECT_EQ(solution.exclusions.low_cn0, 2);
  EXPECT_EQ(solution.exclusions.low_elevation, below_15 - galileo_low);
  EXPECT_EQ(solution.exclusions.unsupported_system, galileo + 1);
  EXPECT_EQ(solution.exclusions.raim, 0);
  EXPECT_EQ(solution.find(SatelliteId{GnssSystem::sbas, 20})->exclusion,
            Exclusion::unsupported_system);
  EXPECT_EQ(solution.num_used + solution.exclusions.low_cn0 + solution.exclusions.low_elevation +
                solution.exclusions.unsupported_system,
            static_cast<int>(solution.satellites.size()));
}

// Indices of the GPS satellites above 30 degrees, where a fault is clearly observable.
std::vector<SatelliteId> high_satellites(const Scene& s, const GnssEpoch& epoch) {
  std::vector<SatelliteId> out;
  for (SatelliteId sat : satellites_of(epoch)) {
    if (generate(s, sat)->elevation_rad > 30.0 * kDeg) out.push_back(sat);
  }
  return out;
}

TEST(GnssSpp, RaimExcludesOneAndThenTwoFaults) {
  const Scene s;
  const GnssEpoch clean = synthesize(s, 15.0);
  const std::vector<SatelliteId> high = high_satellites(s, clean);
  ASSERT_GE(high.size(), 4u);
  GnssEpoch epoch = clean;
  add_to_code(epoch, high[1], 50.0);
  SppSolution solution = solve_spp(epoch, *s.nav, SppOptions{});
  expect_exact(solution, s);
  ASSERT_EQ(solution.raim_excluded.size(), 1u);
  EXPECT_EQ(solution.raim_excluded[0], high[1]);
  EXPECT_EQ(solution.exclusions.raim, 1);
  EXPECT_EQ(solution.find(high[1])->exclusion, Exclusion::raim);

  add_to_code(epoch, high[3], -50.0);
  solution = solve_spp(epoch, *s.nav, SppOptions{});
  expect_exact(solution, s);
  ASSERT_EQ(solution.raim_excluded.size(), 2u);
  EXPECT_TRUE((solution.raim_excluded[0] == high[1] && solution.raim_excluded[1] == high[3]) ||
              (solution.raim_excluded[0] == high[3] && solution.raim_excluded[1] == high[1]));
  EXPECT_EQ(solution.exclusions.raim, 2);

  // Without RAIM the faults stay and pull the solution off.
  SppOptions off;
  off.raim = false;
  solution = solve_spp(epoch, *s.nav, off);
  EXPECT_TRUE(solution.valid());
  EXPECT_GT((solution.position_ecef - s.receiver).norm(), 1.0);
  EXPECT_FALSE(solution.raim_test.passed);
}

TEST(GnssSpp, RaimWithNoiseExcludesExactlyTheFaults) {
  const Scene s;
  const GnssEpoch clean = synthesize(s, 15.0);
  const std::vector<SatelliteId> high = high_satellites(s, clean);
  ASSERT_GE(high.size(), 6u);
  const SppOptions options;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    GnssEpoch epoch = clean;
    // Noise at the model's own sigma, so the chi-square test is calibrated.
    for (GnssObservation& o : epoch.observations) {
      const double el = generate(s, o.sat)->elevation_rad;
      o.pseudorange_m +=
          std::sqrt(measurement_variance(options.noise, Observable::code, o.sat.system, el, 45.0)) *
          normal(rng);
    }
    const SatelliteId a = high[seed % high.size()], b = high[(seed + 2) % high.size()];
    add_to_code(epoch, a, 50.0);
    add_to_code(epoch, b, 50.0);
    const SppSolution solution = solve_spp(epoch, *s.nav, options);
    ASSERT_TRUE(solution.valid()) << seed;
    EXPECT_EQ(solution.raim_excluded.size(), 2u) << seed;
    EXPECT_NE(solution.find(a)->exclusion, Exclusion::none) << seed;
    EXPECT_NE(solution.find(b)->exclusion, Exclusion::none) << seed;
    EXPECT_LT((solution.position_ecef - s.receiver).norm(), 3.0) << seed;
  }
}

TEST(GnssSpp, NormalizedResidualsAndDop) {
  // Two unknowns, five rows: the normalised residual of the row that carries an error is the
  // largest.
  Eigen::MatrixXd H(5, 2);
  H << 1, 0, 0, 1, 1, 1, 1, -1, 2, 1;
  Eigen::VectorXd x(2);
  x << 0.5, -0.25;
  Eigen::VectorXd z = H * x;
  z[2] += 3.0;
  const Eigen::VectorXd variance = Eigen::VectorXd::Ones(5);
  const Eigen::MatrixXd N = H.transpose() * H;
  const Eigen::VectorXd fit = N.ldlt().solve(H.transpose() * z);
  const Eigen::VectorXd r = z - H * fit;
  const Eigen::VectorXd w = normalized_residuals(H, r, variance);
  Eigen::Index k = 0;
  w.maxCoeff(&k);
  EXPECT_EQ(k, 2);
  // A zenith satellite and four at 0 deg elevation around the horizon: HDOP = 1, VDOP from
  // the clock/height correlation.
  std::vector<rtk::AzEl> looks{
      {0.0, 90.0 * kDeg}, {0.0, 0.0}, {90.0 * kDeg, 0.0}, {180.0 * kDeg, 0.0}, {270.0 * kDeg, 0.0}};
  const Dop dop = dilution_of_precision(looks, std::vector<ClockSystem>(5, ClockSystem::gps));
  EXPECT_NEAR(dop.hdop, 1.0, 1e-9);
  EXPECT_NEAR(dop.vdop, std::sqrt(1.0 + 1.0 / 4.0), 1e-9);
  EXPECT_TRUE(std::isnan(dilution_of_precision({}, {}).gdop));
}

TEST(GnssSpp, OptionsFromYaml) {
  const Config config = Config::from_string(R"(
spp:
  systems: [G, E]
  iono_free: true
  raim_probability: 0.99
  mask: {min_cn0_dbhz: 30, min_elevation_deg: 10}
  noise: {model: cn0, code_a_m: 0.5}
  atmosphere: {troposphere: false}
cycle_slip: {doppler_threshold_cycles: 0.3, use_geometry_free: false}
gnss_chi2: {probability: 0.95}
)",
                                            "gnss.yaml");
  const SppOptions spp = config.get<SppOptions>("spp");
  EXPECT_EQ(spp.systems, (std::vector<std::string>{"G", "E"}));
  EXPECT_TRUE(spp.iono_free);
  EXPECT_EQ(spp.raim_probability, 0.99);
  EXPECT_EQ(spp.mask.min_cn0_dbhz, 30.0);
  EXPECT_EQ(spp.mask.min_elevation_deg, 10.0);
  EXPECT_EQ(spp.noise.model, VarianceModel::cn0);
  EXPECT_EQ(spp.noise.code_a_m, 0.5);
  EXPECT_FALSE(spp.atmosphere.troposphere);
  EXPECT_TRUE(spp.atmosphere.ionosphere);
  const CycleSlipOptions slips = config.get<CycleSlipOptions>("cycle_slip");
  EXPECT_EQ(slips.doppler_threshold_cycles, 0.3);
  EXPECT_FALSE(slips.use_geometry_free);
  EXPECT_EQ(config.get<ChiSquareOptions>("gnss_chi2").probability, 0.95);
  EXPECT_THROW(
      Config::from_string("spp: {mask: {min_snr: 3}}\n", "bad.yaml").get<SppOptions>("spp"), Error);
  // A malformed signal name is an error naming the key.
  SppOptions bad;
  bad.signals = {"G1"};
  const Scene s;
  EXPECT_THROW(solve_spp(synthesize(s, 15.0, {GnssSystem::gps}), *s.nav, bad), Error);
}

// ---------------------------------------------------------------------------------------
// Real data

using EnuError = test::EnuAccuracy;
using ErrorAccumulator = test::EnuErrorAccumulator;

TEST(GnssSppRealData, Geonet0759GpsOnly) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const std::string dir = test::shared_data("gnss/geonet_0759_static/");
  const rtk::Navigation nav = rtk::read_rinex_nav({dir + "07590920.05n"});
  const rtk::ObservationFile obs = rtk::read_rinex_obs(dir + "07590920.05o", &nav);
  ASSERT_EQ(obs.epochs.size(), 120u);
  const Eigen::Vector3d truth(-3976219.5082, 3382372.5671, 3652512.9849);
  ErrorAccumulator single(truth), iono_free(truth);
  // GPS alone in 2005: at the end of the hour only five satellites are above 15 degrees
  // (GDOP 30-48), so this receiver gets the 10-degree mask.
  SppOptions options;
  options.mask.min_elevation_deg = 10.0;
  SppOptions if_options = options;
  if_options.iono_free = true;
  int excluded = 0, used = 0;
  for (const GnssEpoch& epoch : obs.epochs) {
    const SppSolution s = solve_spp(epoch, nav, options);
    ASSERT_TRUE(s.valid()) << epoch.t.to_iso_gpst() << " " << to_string(s.status);
    EXPECT_EQ(s.clock_estimated, (std::array<bool, 4>{true, false, false, false}));
    single.add(s.position_ecef);
    excluded += s.exclusions.raim;
    used += s.num_used;
    const SppSolution f = solve_spp(epoch, nav, if_options);
    ASSERT_TRUE(f.valid());
    iono_free.add(f.position_ecef);
  }
  const EnuError e = single.result(), f = iono_free.result();
  std::printf(
      "GEONET 0759 SPP L1 (Klobuchar): horizontal RMS %.2f m (max %.2f), vertical RMS "
      "%.2f m; %.1f satellites/epoch, %d RAIM exclusions\n",
      e.horizontal_rms, e.horizontal_max, e.vertical_rms, used / 120.0, excluded);
  std::printf("GEONET 0759 SPP iono-free: horizontal RMS %.2f m, vertical RMS %.2f m\n",
              f.horizontal_rms, f.vertical_rms);
  // Measured: 0.52 m / 1.08 m (rnx2rtkp with the same options: 0.52 m / 1.09 m, solutions
  // within 7 cm of each other); iono-free 1.06 m horizontal.
  EXPECT_LT(e.horizontal_rms, 1.5);
  EXPECT_LT(e.vertical_rms, 2.5);
  EXPECT_LT(f.horizontal_rms, 2.0);
}

Eigen::Vector3d read_position(const std::string& path) {
  std::ifstream in(path);
  geo::Geodetic g;
  in >> g.latitude_deg >> g.longitude_deg >> g.height_m;
  EXPECT_TRUE(in) << path;
  return geo::geodetic_to_ecef(g);
}

// Static antenna: the displacement between consecutive epochs from TDCP, the epoch-k SPP
// solution as the fixed anchor. Only tracks the slip detector calls continuous, one signal per
// satellite (the one SPP used), satellites SPP used at both epochs.
struct TdcpResult {
  bool ok = false;
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
  int terms = 0;
  int excluded = 0;
};

TdcpResult tdcp_displacement(const GnssEpoch& previous, const SppSolution& previous_spp,
                             const GnssEpoch& current, const SppSolution& current_spp,
                             const SlipReport& slips, const rtk::Navigation& nav,
                             const NoiseOptions& noise) {
  auto find = [](const GnssEpoch& e, SatelliteId sat,
                 std::array<char, 2> code) -> const GnssObservation* {
    for (const GnssObservation& o : e.observations) {
      if (o.sat == sat && o.code == code) return &o;
    }
    return nullptr;
  };
  std::vector<TdcpTerm> terms;
  for (const SppSatellite& s : current_spp.satellites) {
    const SppSatellite* before = previous_spp.find(s.sat);
    if (s.exclusion != Exclusion::none || !before || before->exclusion != Exclusion::none) continue;
    const std::array<char, 2> code = s.code.code;
    if (!slips.is_continuous(s.sat, code)) continue;
    const GnssObservation* o0 = find(previous, s.sat, code);
    const GnssObservation* o1 = find(current, s.sat, code);
    if (!o0 || !o1) continue;
    const auto sat0 = satellite_at_transmission(nav, s.sat, previous.t, o0->pseudorange_m);
    const auto sat1 = satellite_at_transmission(nav, s.sat, current.t, o1->pseudorange_m);
    if (!sat0 || !sat1) continue;
    const double variance = 2.0 * measurement_variance(noise, Observable::phase, s.sat.system,
                                                       s.elevation_rad, o1->cn0_dbhz);
    if (const auto term = make_tdcp_term(*o0, *sat0, *o1, *sat1, variance)) terms.push_back(*term);
  }
  TdcpAnchor anchor;
  anchor.antenna_ecef = previous_spp.position_ecef;
  anchor.clock_bias_m = previous_spp.clock_bias_m;
  TdcpResult result;
  std::vector<bool> active(terms.size(), true);
  // Gauss-Newton on [p, one clock per system]; exclusion of the largest normalised residual
  // while the chi-square test fails (multipath bursts).
  for (int round = 0; round < 5; ++round) {
    Eigen::Vector3d p = anchor.antenna_ecef;
    ClockBiases clock = anchor.clock_bias_m;
    std::vector<size_t> rows;
    Eigen::MatrixXd H;
    Eigen::VectorXd r, var;
    std::array<int, kNumClockSystems> column{{-1, -1, -1, -1}};
    for (int iteration = 0; iteration < 3; ++iteration) {
      rows.clear();
      column = {{-1, -1, -1, -1}};
      int columns = 3;
      for (size_t i = 0; i < terms.size(); ++i) {
        if (!active[i]) continue;
        rows.push_back(i);
        int& c = column[static_cast<size_t>(clock_index(terms[i].clock))];
        if (c < 0) c = columns++;
      }
      if (static_cast<int>(rows.size()) < columns + 1) return result;
      H = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), columns);
      r.resize(H.rows());
      var.resize(H.rows());
      for (size_t k = 0; k < rows.size(); ++k) {
        const TdcpTerm& term = terms[rows[k]];
        const TdcpLinearization lin = linearize_tdcp(term, anchor, p, clock);
        const Eigen::Index row = static_cast<Eigen::Index>(k);
        H.block<1, 3>(row, 0) = lin.d_position;
        H(row, column[static_cast<size_t>(clock_index(term.clock))]) = 1.0;
        r[row] = lin.residual_m;
        var[row] = lin.variance_m2;
      }
      const Eigen::MatrixXd W = var.cwiseInverse().asDiagonal();
      const Eigen::VectorXd dx = (H.transpose() * W * H).ldlt().solve(H.transpose() * W * r);
      p += dx.head<3>();
      for (int s = 0; s < kNumClockSystems; ++s) {
        if (column[static_cast<size_t>(s)] >= 0) clock[s] += dx[column[static_cast<size_t>(s)]];
      }
    }
    // Residuals at the solution.
    for (size_t k = 0; k < rows.size(); ++k) {
      r[static_cast<Eigen::Index>(k)] = linearize_tdcp(terms[rows[k]], anchor, p, clock).residual_m;
    }
    const int dof = static_cast<int>(rows.size()) - static_cast<int>(H.cols());
    const double ssr = r.cwiseAbs2().cwiseQuotient(var).sum();
    if (ssr < chi_square_quantile(0.999, dof) ||
        static_cast<Eigen::Index>(rows.size()) <= H.cols() + 2) {
      result.ok = true;
      result.displacement = p - anchor.antenna_ecef;
      result.terms = static_cast<int>(rows.size());
      return result;
    }
    Eigen::Index worst = 0;
    normalized_residuals(H, r, var).maxCoeff(&worst);
    active[rows[static_cast<size_t>(worst)]] = false;
    ++result.excluded;
  }
  return result;
}

TEST(GnssSppRealData, SeptentrioStaticMultiSystem) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const std::string dir = test::shared_data("gnss/septentrio_static/");
  const rtk::Navigation nav = rtk::read_rinex_nav({dir + "base.nav"});
  const rtk::ObservationFile obs = rtk::read_rinex_obs(dir + "rover.obs", &nav);
  ASSERT_EQ(obs.epochs.size(), 301u);
  const Eigen::Vector3d truth = read_position(dir + "rover_position.txt");
  const SppOptions options;
  ErrorAccumulator error(truth);
  double speed2 = 0.0, tdcp2 = 0.0, tdcp_max = 0.0;
  int velocities = 0, tdcp_epochs = 0, tdcp_terms = 0, tdcp_excluded = 0, raim = 0, used = 0;
  std::array<int, 7> per_system{};
  ExclusionCounts reasons;
  CycleSlipDetector slips;
  int slipped = 0, continuous = 0;
  std::optional<SppSolution> previous;
  const GnssEpoch* previous_epoch = nullptr;
  for (const GnssEpoch& epoch : obs.epochs) {
    const SppSolution s = solve_spp(epoch, nav, options);
    const SlipReport slip = slips.update(epoch);
    slipped += slip.slipped;
    continuous += slip.continuous;
    ASSERT_TRUE(s.valid()) << epoch.t.to_iso_gpst() << " " << to_string(s.status);
    error.add(s.position_ecef);
    raim += s.exclusions.raim;
    used += s.num_used;
    reasons.low_cn0 += s.exclusions.low_cn0;
    reasons.low_elevation += s.exclusions.low_elevation;
    for (size_t k = 0; k < per_system.size(); ++k) per_system[k] += s.used_per_system[k];
    EXPECT_TRUE(s.clock_estimated[clock_index(ClockSystem::galileo)]);
    EXPECT_TRUE(s.clock_estimated[clock_index(ClockSystem::beidou)]);
    if (s.has_velocity) {
      speed2 += s.velocity_ecef.squaredNorm();
      ++velocities;
    }
    if (previous) {
      const TdcpResult t =
          tdcp_displacement(*previous_epoch, *previous, epoch, s, slip, nav, options.noise);
      if (t.ok) {
        tdcp2 += t.displacement.squaredNorm();
        tdcp_max = std::max(tdcp_max, t.displacement.norm());
        tdcp_terms += t.terms;
        tdcp_excluded += t.excluded;
        ++tdcp_epochs;
      }
    }
    previous = s;
    previous_epoch = &epoch;
  }
  const EnuError e = error.result();
  const double speed_rms = std::sqrt(speed2 / std::max(velocities, 1));
  const double tdcp_rms = std::sqrt(tdcp2 / std::max(tdcp_epochs, 1));
  const double n = static_cast<double>(obs.epochs.size());
  std::printf(
      "Septentrio SPP: horizontal RMS %.2f m (max %.2f), vertical RMS %.2f m; %.1f "
      "satellites/epoch (G %.1f R %.1f E %.1f C %.1f J %.1f); masked/epoch: C/N0 %.1f, "
      "elevation %.1f; %d RAIM exclusions\n",
      e.horizontal_rms, e.horizontal_max, e.vertical_rms, used / n, per_system[0] / n,
      per_system[1] / n, per_system[2] / n, per_system[3] / n, per_system[4] / n,
      reasons.low_cn0 / n, reasons.low_elevation / n, raim);
  std::printf("Septentrio Doppler velocity: RMS %.4f m/s over %d epochs\n", speed_rms, velocities);
  std::printf(
      "Septentrio TDCP displacement: RMS %.4f m (max %.4f) over %d epoch pairs, %.1f "
      "terms/pair, %d excluded; slip detector: %d continuous, %d slipped\n",
      tdcp_rms, tdcp_max, tdcp_epochs, tdcp_terms / std::max(1.0, tdcp_epochs * 1.0), tdcp_excluded,
      continuous, slipped);
  // Measured: 2.95 m horizontal (a steady 2.8 m to the north: Klobuchar at the 2024 solar
  // maximum; iono-free gives about 1 m; rnx2rtkp with QZSS 2.52 m), 1.60 m vertical;
  // Doppler speed 0.011 m/s; TDCP 2.0 mm.
  EXPECT_LT(e.horizontal_rms, 4.0);
  EXPECT_LT(e.vertical_rms, 3.0);
  EXPECT_EQ(velocities, 301);
  EXPECT_LT(speed_rms, 0.03);
  EXPECT_GE(tdcp_epochs, 295);
  EXPECT_LT(tdcp_rms, 0.01);
  EXPECT_LT(tdcp_max, 0.03);
  // A static open-sky antenna: slips are rare (LLI-flagged ones, weak BeiDou GEO signals).
  EXPECT_LT(slipped, continuous / 500);
}

}  // namespace
}  // namespace livgo::gnss
