// The carrier-levelled ionosphere (gnss/ionosphere_leveller.hpp): exact on noise-free
// observations, arcs restarted by slips, lost lock and gaps, and on the simulator's noisy
// open-sky observations closer to the true slant delay than Klobuchar, within its own sigma;
// and the inverse-variance combination the pseudorange models use.
#include "estimator/gnss/ionosphere_leveller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/navigation.hpp"
#include "estimator/gnss/measurement_models.hpp"
#include "sim/gnss_constellation.hpp"
#include "sim/gnss_simulator.hpp"

namespace livgo::gnss {
namespace {

constexpr double kF1 = 1575.42e6, kF2 = 1227.60e6;
const double kGamma = (kF1 / kF2) * (kF1 / kF2);
const SatelliteId kSat{GnssSystem::gps, 7};

GnssObservation signal(std::array<char, 2> code, double f, double range, double iono_f,
                       double ambiguity_cycles) {
  GnssObservation o;
  o.sat = kSat;
  o.code = code;
  o.frequency_hz = f;
  o.pseudorange_m = range + iono_f;
  o.carrier_phase_cycles = (range - iono_f) * f / kSpeedOfLight + ambiguity_cycles;
  o.cn0_dbhz = 45.0;
  return o;
}

// One GPS satellite on L1 C/A and L2C, range moving 500 m/s, L1 ionosphere `iono_l1`.
GnssEpoch epoch_at(double t_s, double iono_l1, double l2_ambiguity = 3.0) {
  GnssEpoch e;
  e.t = Time::from_seconds(1.4e9 + t_s);
  const double range = 2.2e7 + 500.0 * t_s;
  e.observations.push_back(signal({{'1', 'C'}}, kF1, range, iono_l1, 11.0));
  e.observations.push_back(signal({{'2', 'L'}}, kF2, range, kGamma * iono_l1, l2_ambiguity));
  return e;
}

IonosphereLevellerOptions enabled() {
  IonosphereLevellerOptions o;
  o.enable = true;
  o.min_epochs = 5;
  return o;
}

TEST(IonosphereLeveller, NoiseFreeArcGivesTheDelayFromItsMinimumLengthOn) {
  const rtk::Navigation navigation;
  IonosphereLeveller leveller(enabled());
  for (int k = 0; k < 20; ++k) {
    const double iono = 4.0 + 0.01 * k;  // the phase follows its change
    GnssEpoch e = epoch_at(k, iono);
    leveller.annotate(e, navigation);
    for (const GnssObservation& o : e.observations) {
      if (k < 4) {
        EXPECT_TRUE(std::isnan(o.ionosphere_l1_m)) << k;
      } else {
        EXPECT_NEAR(o.ionosphere_l1_m, iono, 0.01 * 2.5 + 1e-6) << k;  // the mean lags the ramp
        EXPECT_GT(o.ionosphere_l1_std_m, 0.0);
      }
    }
  }
  EXPECT_EQ(leveller.arcs_started(), 1);
  EXPECT_EQ(leveller.arcs_levelled(), 1);
}

TEST(IonosphereLeveller, ConstantDelayIsExactAndSlipsLostLockAndGapsRestartTheArc) {
  const rtk::Navigation navigation;
  IonosphereLeveller leveller(enabled());
  auto check = [&](GnssEpoch e, bool expect_estimate, const char* what) {
    leveller.annotate(e, navigation);
    const double v = e.observations.front().ionosphere_l1_m;
    if (expect_estimate) {
      EXPECT_NEAR(v, 3.0, 1e-6) << what;
    } else {
      EXPECT_TRUE(std::isnan(v)) << what;
    }
  };
  for (int k = 0; k < 6; ++k) check(epoch_at(k, 3.0), k >= 4, "first arc");
  // Seven cycles on L2: a new arc, no estimate until it is long enough again.
  for (int k = 6; k < 12; ++k) check(epoch_at(k, 3.0, 10.0), k >= 10, "after the slip");
  EXPECT_EQ(leveller.arcs_started(), 2);
  GnssEpoch lost = epoch_at(12, 3.0, 10.0);
  lost.observations[1].lli = 1;
  check(lost, false, "lost lock");
  EXPECT_EQ(leveller.arcs_started(), 3);
  for (int k = 13; k < 17; ++k) check(epoch_at(k, 3.0, 10.0), k >= 16, "after lost lock");
  check(epoch_at(30, 3.0, 10.0), false, "after a 13 s gap");
  EXPECT_EQ(leveller.arcs_started(), 4);
  // An epoch not after the previous one changes nothing and is not annotated.
  check(epoch_at(30, 3.0, 10.0), false, "repeated epoch");
  EXPECT_EQ(leveller.arcs_started(), 4);
}

TEST(IonosphereLeveller, OffOrSingleFrequencyLeavesTheEpochAlone) {
  const rtk::Navigation navigation;
  IonosphereLeveller off;
  GnssEpoch e = epoch_at(0, 3.0);
  for (int k = 0; k < 10; ++k) {
    e = epoch_at(k, 3.0);
    off.annotate(e, navigation);
  }
  EXPECT_TRUE(std::isnan(e.observations[0].ionosphere_l1_m));
  IonosphereLeveller on(enabled());
  for (int k = 0; k < 10; ++k) {
    e = epoch_at(k, 3.0);
    e.observations.pop_back();  // L1 only
    on.annotate(e, navigation);
  }
  EXPECT_TRUE(std::isnan(e.observations[0].ionosphere_l1_m));
  EXPECT_EQ(on.arcs_started(), 0);
}

TEST(IonosphereLeveller, BatchGivesEveryEpochTheWholeArcsLevel) {
  // Noisy code: the running level wanders while the arc grows; the batch pass's level is the
  // running one's final value from the arc's first epoch on.
  const rtk::Navigation navigation;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<GnssEpoch> epochs;
  for (int k = 0; k < 60; ++k) {
    GnssEpoch e = epoch_at(k, 3.0);
    e.observations[0].pseudorange_m += noise(rng);
    e.observations[1].pseudorange_m += noise(rng);
    if (k == 30) e.observations[1].lli = 1;  // a second arc from epoch 30
    epochs.push_back(e);
  }
  IonosphereLeveller running(enabled());
  IonosphereLeveller first_pass(enabled());  // observe(): the same arcs, nothing written
  std::vector<double> running_values;
  for (GnssEpoch e : epochs) {
    first_pass.observe(e, navigation);
    running.annotate(e, navigation);
    running_values.push_back(e.observations[0].ionosphere_l1_m);
  }
  IonosphereLeveller batch(enabled());
  batch.use_final_levels(first_pass.final_levels());
  for (int k = 0; k < 60; ++k) {
    GnssEpoch e = epochs[static_cast<size_t>(k)];
    batch.annotate(e, navigation);
    const double v = e.observations[0].ionosphere_l1_m;
    ASSERT_TRUE(std::isfinite(v)) << k;  // from each arc's first epoch on
    const int last_of_arc = k < 30 ? 29 : 59;
    EXPECT_NEAR(v, running_values[static_cast<size_t>(last_of_arc)], 1e-6) << k;
  }
  EXPECT_EQ(batch.arcs_levelled(), 2);
}

TEST(IonosphereCorrection, CombinesKlobucharAndTheLevelledEstimateByTheirVariances) {
  CodeMeasurement code;
  code.iono_scale = 1.0;
  AtmosphereDelays atmosphere;
  atmosphere.ionosphere_l1_m = 4.0;
  // Klobuchar alone: sigma = fraction * delay.
  IonosphereCorrection c = ionosphere_correction(code, atmosphere, 0.5);
  EXPECT_DOUBLE_EQ(c.delay_l1_m, 4.0);
  EXPECT_DOUBLE_EQ(c.sigma_l1_m, 2.0);
  // Levelled 3.0 +- 1.0 against 4.0 +- 2.0: weights 1 and 1/4.
  code.levelled_ionosphere_l1_m = 3.0;
  code.levelled_ionosphere_l1_std_m = 1.0;
  c = ionosphere_correction(code, atmosphere, 0.5);
  EXPECT_NEAR(c.delay_l1_m, (3.0 + 4.0 / 4.0) / 1.25, 1e-12);
  EXPECT_NEAR(c.sigma_l1_m, std::sqrt(1.0 / 1.25), 1e-12);
  // Klobuchar off: the levelled estimate alone.
  atmosphere.ionosphere_l1_m = 0.0;
  c = ionosphere_correction(code, atmosphere, 0.5);
  EXPECT_DOUBLE_EQ(c.delay_l1_m, 3.0);
  EXPECT_DOUBLE_EQ(c.sigma_l1_m, 1.0);
  // Iono-free codes carry no ionosphere.
  code.iono_free = true;
  code.iono_scale = 0.0;
  c = ionosphere_correction(code, atmosphere, 0.5);
  EXPECT_DOUBLE_EQ(c.delay_l1_m, 0.0);
  EXPECT_DOUBLE_EQ(c.sigma_l1_m, 0.0);
}

TEST(IonosphereLeveller, SimulatedOpenSkyBeatsKlobucharWithinItsOwnSigma) {
  // The simulator's default ionosphere: Klobuchar off by 30 % (half common to all
  // satellites), slowly varying; receiver noise on both frequencies; a static receiver.
  sim::GnssConstellationOptions constellation;
  constellation.duration_s = 1800.0;
  const sim::GnssConstellation c = sim::generate_constellation(constellation);
  auto nav =
      std::make_shared<rtk::Navigation>(rtk::make_navigation(c.kepler, c.glonass, c.klobuchar));
  const Time start = sim::constellation_epoch(constellation).add_seconds(600.0);
  sim::GnssSimOptions options;
  options.rate_hz = 1;
  options.clock_jumps = false;
  sim::GnssSimulator simulator(options, nav);
  const geo::EnuFrame site(geo::Geodetic{35.1347, 136.9776, 104.9});
  IonosphereLevellerOptions lo;
  lo.enable = true;
  IonosphereLeveller leveller(lo);
  double levelled2 = 0.0, klobuchar2 = 0.0, within = 0.0;
  int n = 0;
  for (int k = 0; k < 600; ++k) {
    sim::GnssSimEpoch s =
        simulator.simulate(start.add_seconds(k), site.origin_ecef(), Eigen::Vector3d::Zero());
    leveller.annotate(s.epoch, *nav);
    if (k < 120) continue;  // arcs of two minutes and more
    for (const auto& truth : s.truth.satellites) {
      if (!truth.received) continue;
      for (const GnssObservation& o : s.epoch.observations) {
        if (o.sat != truth.sat || !std::isfinite(o.ionosphere_l1_m)) continue;
        const double e = o.ionosphere_l1_m - truth.iono_l1_m;
        levelled2 += e * e;
        klobuchar2 +=
            (truth.iono_l1_model_m - truth.iono_l1_m) * (truth.iono_l1_model_m - truth.iono_l1_m);
        within += std::abs(e) < 3.0 * o.ionosphere_l1_std_m ? 1.0 : 0.0;
        ++n;
        break;
      }
    }
  }
  ASSERT_GT(n, 3000);
  const double levelled = std::sqrt(levelled2 / n), klobuchar = std::sqrt(klobuchar2 / n);
  std::printf("levelled ionosphere RMS error %.3f m, Klobuchar %.3f m, within 3 sigma %.1f %%\n",
              levelled, klobuchar, 100.0 * within / n);
  EXPECT_LT(levelled, 0.5 * klobuchar);
  EXPECT_GT(within / n, 0.95);
}

}  // namespace
}  // namespace livgo::gnss
