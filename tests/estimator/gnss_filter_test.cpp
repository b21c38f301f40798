// The GNSS-only EKF (gnss_filter) and the solver of `livgo gnss solve` (gnss_solver): on the
// simulator's observations of a receiver driving at constant velocity (noise-free, noisy, with
// a receiver clock jump, and with NLOS reflections on a third of the sky), and on the shared
// real recordings (GEONET 0759, Septentrio static rover) against their surveyed positions,
// side by side with SPP and with RTKLIB's own rnx2rtkp in single mode.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"
#include "estimator/gnss/gnss_filter.hpp"
#include "estimator/gnss/gnss_solver.hpp"
#include "sim/gnss_constellation.hpp"
#include "sim/gnss_simulator.hpp"
#include "tests/estimator/gnss_test_support.hpp"
#include "tests/test_data.hpp"

namespace livgo::gnss {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------
// Simulated drive

struct Constellation {
  std::shared_ptr<const rtk::Navigation> nav;
  Time start;
  Constellation() {
    sim::GnssConstellationOptions options;
    options.duration_s = 1800.0;
    const sim::GnssConstellation c = sim::generate_constellation(options);
    nav = std::make_shared<rtk::Navigation>(rtk::make_navigation(c.kepler, c.glonass, c.klobuchar));
    start = sim::constellation_epoch(options).add_seconds(600.0);
  }
};

const Constellation& constellation() {
  static const Constellation c;
  return c;
}

const geo::EnuFrame& nagoya() {
  static const geo::EnuFrame frame(geo::Geodetic{35.1347, 136.9776, 104.9});
  return frame;
}

// A car at 8 m/s east, 3 m/s north, climbing 0.2 m/s.
const Eigen::Vector3d kVelocityEnu(8.0, 3.0, 0.2);

Eigen::Vector3d velocity_ecef() {
  return nagoya().rotation_from_ecef().transpose() * kVelocityEnu;
}

// Open sky, no atmosphere model errors, no walls: what is left is the receiver's noise (code
// 0.3 m / sin el, phase 2-3 mm, Doppler 0.03-0.1 Hz), its clock and the cycle slips.
sim::GnssSimOptions clean_sky() {
  sim::GnssSimOptions o;
  o.rate_hz = 1;
  o.iono_residual_fraction = 0.0;
  o.tropo_residual_zenith_m = 0.0;
  o.clock_jumps = false;
  return o;
}

// `blocked(epoch, look)`: whether the world blocks that line of sight at that epoch.
using Blockage = std::function<bool(int, const rtk::AzEl&)>;

std::vector<sim::GnssSimEpoch> drive(const sim::GnssSimOptions& options, int epochs,
                                     const Blockage& blocked = {}) {
  const Constellation& c = constellation();
  sim::GnssSimulator simulator(options, c.nav);
  std::vector<sim::GnssSimEpoch> out;
  const Eigen::Vector3d v = velocity_ecef();
  for (int i = 0; i < epochs; ++i) {
    sim::VisibilityFunction visibility;
    if (blocked) {
      visibility = [&blocked, i](const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
        sim::LineOfSight los;
        los.blocked = blocked(i, rtk::azimuth_elevation(rx, sat));
        return los;
      };
    }
    const Eigen::Vector3d p = nagoya().origin_ecef() + v * static_cast<double>(i);
    out.push_back(simulator.simulate(c.start.add_seconds(i), p, v, visibility));
  }
  return out;
}

struct TrackError {
  double position_rms = 0.0, position_max = 0.0;
  double velocity_rms = 0.0, velocity_max = 0.0;
  // |(p_k - p_k-1) - (truth_k - truth_k-1)|: how smooth the track is.
  double displacement_rms = 0.0;
  int epochs = 0;
};

// Errors from epoch `from` on (the first epochs converge from the SPP start).
TrackError track_error(const std::vector<FilterEpoch>& solution,
                       const std::vector<sim::GnssSimEpoch>& truth, size_t from = 10) {
  TrackError e;
  double p2 = 0.0, v2 = 0.0, d2 = 0.0;
  int displacements = 0;
  const Eigen::Vector3d v = velocity_ecef();
  for (size_t i = from; i < solution.size(); ++i) {
    EXPECT_TRUE(solution[i].valid()) << i << " " << to_string(solution[i].status);
    const double p = (solution[i].position_ecef - truth[i].truth.antenna_ecef).norm();
    const double dv = (solution[i].velocity_ecef - v).norm();
    p2 += p * p;
    v2 += dv * dv;
    e.position_max = std::max(e.position_max, p);
    e.velocity_max = std::max(e.velocity_max, dv);
    ++e.epochs;
    if (i > from) {
      const Eigen::Vector3d d = (solution[i].position_ecef - solution[i - 1].position_ecef) -
                                (truth[i].truth.antenna_ecef - truth[i - 1].truth.antenna_ecef);
      d2 += d.squaredNorm();
      ++displacements;
    }
  }
  e.position_rms = std::sqrt(p2 / std::max(1, e.epochs));
  e.velocity_rms = std::sqrt(v2 / std::max(1, e.epochs));
  e.displacement_rms = std::sqrt(d2 / std::max(1, displacements));
  return e;
}

std::vector<FilterEpoch> run_filter(const std::vector<sim::GnssSimEpoch>& epochs,
                                    const GnssFilterOptions& options = {},
                                    const SppOptions& spp = {}) {
  GnssFilter filter(*constellation().nav, spp, options);
  std::vector<FilterEpoch> out;
  for (const sim::GnssSimEpoch& e : epochs) out.push_back(filter.process(e.epoch));
  return out;
}

TEST(GnssFilter, NoiseFreeDriveGivesTheTruth) {
  sim::GnssSimOptions o = clean_sky();
  o.enable_noise = false;
  o.cycle_slip_rate_per_hour = 0.0;
  const std::vector<sim::GnssSimEpoch> truth = drive(o, 60);
  const std::vector<FilterEpoch> solution = run_filter(truth);
  ASSERT_EQ(solution.front().status, FilterStatus::initialized);
  // From the first epoch: SPP starts it exactly, the filter stays there.
  const TrackError e = track_error(solution, truth, 0);
  std::printf("noise-free drive: position max %.2e m, velocity max %.2e m/s\n", e.position_max,
              e.velocity_max);
  // Measured: 0.04 mm, 1.05 mm/s (the simulator's Doppler includes the atmosphere's rate of
  // change along the drive, which the Doppler model leaves out).
  EXPECT_LT(e.position_max, 1e-3);
  EXPECT_LT(e.velocity_max, 3e-3);
  for (size_t i = 1; i < solution.size(); ++i) {
    EXPECT_EQ(solution[i].status, FilterStatus::updated) << i;
    EXPECT_EQ(solution[i].count(MeasurementType::pseudorange).gate, 0) << i;
    EXPECT_EQ(solution[i].count(MeasurementType::pseudorange).robust, 0) << i;
    EXPECT_GE(solution[i].count(MeasurementType::tdcp).used, 15) << i;
    EXPECT_GE(solution[i].count(MeasurementType::doppler).used, 15) << i;
    EXPECT_EQ(solution[i].num_used, solution[i].count(MeasurementType::pseudorange).accepted());
    EXPECT_FALSE(solution[i].clock_reset);
  }
}

TEST(GnssFilter, TracksANoisyDriveToDecimetres) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 240);
  const std::vector<FilterEpoch> solution = run_filter(truth);
  const TrackError e = track_error(solution, truth);
  // SPP of the same epochs, for scale.
  double spp2 = 0.0;
  for (size_t i = 10; i < solution.size(); ++i) {
    spp2 += (solution[i].spp.position_ecef - truth[i].truth.antenna_ecef).squaredNorm();
  }
  const double spp_rms = std::sqrt(spp2 / (solution.size() - 10));
  std::printf(
      "noisy drive: filter position RMS %.3f m (max %.3f; SPP %.3f), velocity RMS %.4f m/s "
      "(max %.4f), displacement error RMS %.4f m\n",
      e.position_rms, e.position_max, spp_rms, e.velocity_rms, e.velocity_max,
      e.displacement_rms);
  // Measured: 0.09 m (max 0.23; SPP 0.75 m), 0.013 m/s (Doppler: the acceleration noise of
  // a car leaves the velocity to it), 9 mm.
  EXPECT_LT(e.position_rms, 0.25);
  EXPECT_LT(e.position_max, 0.6);
  EXPECT_LT(e.position_rms, 0.5 * spp_rms);
  EXPECT_LT(e.velocity_rms, 0.025);
  EXPECT_LT(e.displacement_rms, 0.015);
}

// A 10 Hz receiver whose first epoch is simulated 3 m above the track (a first SPP fix that
// far off, as the urban drive's seed 2 had, 2.6 m): with the code weighted as correlated over
// 30 s each epoch counts 1/300 and the filter still sits metres high 15 s later; with the
// fusion's 1 s it has come down to the track. (The simulator's code noise is white from epoch
// to epoch, which is what 1 s assumes.)
double height_error_after_a_high_first_fix(double code_correlation_time_s) {
  sim::GnssSimOptions o = clean_sky();
  o.rate_hz = 10;
  const Constellation& c = constellation();
  sim::GnssSimulator simulator(o, c.nav);
  const Eigen::Vector3d v = velocity_ecef();
  const Eigen::Vector3d up = nagoya().rotation_from_ecef().row(2).transpose();
  GnssFilterOptions options;
  options.code_correlation_time_s = code_correlation_time_s;
  GnssFilter filter(*c.nav, SppOptions{}, options);
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.1 * i;
    const Eigen::Vector3d truth = nagoya().origin_ecef() + v * t;
    const Eigen::Vector3d simulated_at = i == 0 ? Eigen::Vector3d(truth + 3.0 * up) : truth;
    const sim::GnssSimEpoch e = simulator.simulate(c.start.add_seconds(t), simulated_at, v, {});
    const FilterEpoch f = filter.process(e.epoch);
    if (i >= 150 && f.valid()) {  // 15-20 s
      sum += (f.position_ecef - truth).dot(up);
      ++n;
    }
  }
  EXPECT_GT(n, 40);
  return sum / std::max(1, n);
}

TEST(GnssFilter, AFirstFixOffTheTrackDoesNotHoldA10HzFilter) {
  const double fusion = height_error_after_a_high_first_fix(1.0);
  const double thirty = height_error_after_a_high_first_fix(30.0);
  std::printf("first fix 3 m high, mean height error 15-20 s later: 1 s %.2f m, 30 s %.2f m\n",
              fusion, thirty);
  EXPECT_LT(std::abs(fusion), 0.5);
  EXPECT_GT(thirty, 1.0);
}

TEST(GnssFilter, TdcpMakesTheTrackSmootherThanDopplerAlone) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 180);
  const TrackError with = track_error(run_filter(truth), truth);
  GnssFilterOptions doppler_only;
  doppler_only.use_tdcp = false;
  const TrackError without = track_error(run_filter(truth, doppler_only), truth);
  std::printf(
      "displacement error RMS: with TDCP %.4f m, Doppler only %.4f m; position RMS %.3f / %.3f "
      "m\n",
      with.displacement_rms, without.displacement_rms, with.position_rms, without.position_rms);
  // Measured: 9.7 mm against 19.6 mm. What is left with TDCP is the pull of the code
  // (code_correlation_time_s trades it against convergence: 4.7 mm at 600 s).
  EXPECT_LT(with.displacement_rms, 0.6 * without.displacement_rms);
  EXPECT_LT(with.position_rms, without.position_rms);
}

TEST(GnssFilter, ReceiverClockJumpIsAbsorbed) {
  sim::GnssSimOptions o = clean_sky();
  // u-blox style: the clock starts just below 1 ms and jumps back within seconds.
  o.clock_jumps = true;
  o.clock_initial_bias_s = 0.99e-3;
  o.clock_initial_drift_sps = 2e-6;
  const std::vector<sim::GnssSimEpoch> truth = drive(o, 60);
  int jumps = 0;
  for (const auto& e : truth) jumps += e.truth.clock_jumped ? 1 : 0;
  ASSERT_GE(jumps, 1);
  const std::vector<FilterEpoch> solution = run_filter(truth);
  int resets = 0;
  for (size_t i = 0; i < solution.size(); ++i) {
    if (solution[i].clock_reset) {
      ++resets;
      EXPECT_TRUE(truth[i].truth.clock_jumped) << i;
      EXPECT_NE(solution[i].note.find("clock jump"), std::string::npos);
    }
    EXPECT_NE(solution[i].status, FilterStatus::reinitialized) << i;
  }
  EXPECT_EQ(resets, jumps);
  const TrackError e = track_error(solution, truth);
  std::printf("clock jumps %d: position RMS %.3f m, displacement error RMS %.4f m\n", jumps,
              e.position_rms, e.displacement_rms);
  // Measured: 0.16 m, 13 mm.
  EXPECT_LT(e.position_rms, 0.3);
  EXPECT_LT(e.displacement_rms, 0.02);
}

TEST(GnssFilter, NlosOnAThirdOfTheSkyIsRejected) {
  sim::GnssSimOptions o = clean_sky();
  o.cycle_slip_rate_per_hour = 0.0;
  o.nlos_probability = 1.0;
  o.nlos_extra_path_min_m = 50.0;
  o.nlos_extra_path_max_m = 50.0;
  o.nlos_cn0_penalty_db = 0.0;  // so the C/N0 mask cannot do the work
  constexpr int kFirst = 100, kLast = 129;
  const Blockage blocked = [](int epoch, const rtk::AzEl& look) {
    return epoch >= kFirst && epoch <= kLast && look.azimuth_rad < 2.0 * kPi / 3.0;
  };
  const std::vector<sim::GnssSimEpoch> clean = drive(o, 180);
  const std::vector<sim::GnssSimEpoch> nlos = drive(o, 180, blocked);
  const std::vector<FilterEpoch> reference = run_filter(clean);
  const std::vector<FilterEpoch> solution = run_filter(nlos);
  int nlos_satellites = 0, rejected = 0, by_raim = 0, by_gate = 0, by_robust = 0, all = 0;
  double shift_max = 0.0, error_max = 0.0;
  for (int i = kFirst; i <= kLast + 5; ++i) {
    const FilterEpoch& e = solution[static_cast<size_t>(i)];
    ASSERT_TRUE(e.valid()) << i;
    EXPECT_NE(e.status, FilterStatus::reinitialized) << i << " " << e.note;
    shift_max = std::max(shift_max,
                         (e.position_ecef - reference[static_cast<size_t>(i)].position_ecef).norm());
    error_max = std::max(error_max,
                         (e.position_ecef - nlos[static_cast<size_t>(i)].truth.antenna_ecef).norm());
    for (const sim::GnssSatelliteTruth& s : nlos[static_cast<size_t>(i)].truth.satellites) {
      const SatelliteOutcome* outcome = e.find(s.sat);
      if (!outcome) continue;
      const Outcome code = outcome->of(MeasurementType::pseudorange);
      if (code == Outcome::masked || code == Outcome::unavailable) continue;
      ++all;
      if (!s.nlos) continue;
      ++nlos_satellites;
      by_raim += code == Outcome::raim;
      by_gate += code == Outcome::gate;
      by_robust += code == Outcome::robust;
      rejected += code == Outcome::raim || code == Outcome::gate || code == Outcome::robust;
    }
  }
  std::printf(
      "NLOS (+50 m on %d of %d satellite-epochs): %d rejected (RAIM %d, gate %d, robust %d); "
      "largest shift from the clean run %.3f m, largest error %.3f m\n",
      nlos_satellites, all, rejected, by_raim, by_gate, by_robust, shift_max, error_max);
  ASSERT_GT(nlos_satellites, all / 5);
  EXPECT_GE(rejected, nlos_satellites * 95 / 100);
  EXPECT_LT(shift_max, 1.0);
  EXPECT_LT(error_max, 1.5);
  // The robust steps of the filter do part of the work, not RAIM alone.
  EXPECT_GT(by_gate + by_robust, 0);
}

TEST(GnssFilter, NlosWithoutRaimIsStillRejectedByTheFilter) {
  sim::GnssSimOptions o = clean_sky();
  o.cycle_slip_rate_per_hour = 0.0;
  o.nlos_probability = 1.0;
  o.nlos_extra_path_min_m = 50.0;
  o.nlos_extra_path_max_m = 50.0;
  o.nlos_cn0_penalty_db = 0.0;
  const Blockage blocked = [](int epoch, const rtk::AzEl& look) {
    return epoch >= 100 && epoch <= 129 && look.azimuth_rad < 2.0 * kPi / 3.0;
  };
  const std::vector<sim::GnssSimEpoch> nlos = drive(o, 140, blocked);
  SppOptions no_raim;
  no_raim.raim = false;
  const std::vector<FilterEpoch> solution = run_filter(nlos, {}, no_raim);
  double error_max = 0.0, spp_error_max = 0.0;
  for (size_t i = 100; i < 140; ++i) {
    error_max = std::max(error_max, (solution[i].position_ecef - nlos[i].truth.antenna_ecef).norm());
    spp_error_max =
        std::max(spp_error_max, (solution[i].spp.position_ecef - nlos[i].truth.antenna_ecef).norm());
    EXPECT_EQ(solution[i].count(MeasurementType::pseudorange).raim, 0);
  }
  std::printf("NLOS without RAIM: filter error max %.3f m, SPP error max %.3f m\n", error_max,
              spp_error_max);
  EXPECT_GT(spp_error_max, 5.0);  // the faults are real
  EXPECT_LT(error_max, 1.5);
}

// Reflections too short for the gate: the robust step down-weights or drops them.
TEST(GnssFilter, ShortNlosIsDeweightedByTheRobustStep) {
  sim::GnssSimOptions o = clean_sky();
  o.cycle_slip_rate_per_hour = 0.0;
  o.nlos_probability = 1.0;
  o.nlos_extra_path_min_m = 12.0;
  o.nlos_extra_path_max_m = 12.0;
  o.nlos_cn0_penalty_db = 0.0;
  const Blockage blocked = [](int epoch, const rtk::AzEl& look) {
    return epoch >= 100 && epoch <= 159 && look.azimuth_rad < 2.0 * kPi / 3.0;
  };
  const std::vector<sim::GnssSimEpoch> nlos = drive(o, 160, blocked);
  SppOptions no_raim;
  no_raim.raim = false;
  GnssFilterOptions plain;
  plain.robust = false;
  const std::vector<FilterEpoch> robust = run_filter(nlos, {}, no_raim);
  const std::vector<FilterEpoch> gated = run_filter(nlos, plain, no_raim);
  double robust2 = 0.0, gated2 = 0.0;
  int deweighted = 0, dropped = 0, nlos_rows = 0;
  for (size_t i = 100; i < 160; ++i) {
    robust2 += (robust[i].position_ecef - nlos[i].truth.antenna_ecef).squaredNorm();
    gated2 += (gated[i].position_ecef - nlos[i].truth.antenna_ecef).squaredNorm();
    for (const sim::GnssSatelliteTruth& s : nlos[i].truth.satellites) {
      const SatelliteOutcome* outcome = robust[i].find(s.sat);
      if (!s.nlos || !outcome) continue;
      const Outcome code = outcome->of(MeasurementType::pseudorange);
      if (code == Outcome::masked) continue;
      ++nlos_rows;
      deweighted += code == Outcome::deweighted;
      dropped += code == Outcome::robust || code == Outcome::gate;
    }
  }
  const double robust_rms = std::sqrt(robust2 / 60), gated_rms = std::sqrt(gated2 / 60);
  std::printf(
      "NLOS +12 m without RAIM: position RMS %.3f m robust, %.3f m gate only; of %d NLOS "
      "pseudoranges %d deweighted, %d dropped\n",
      robust_rms, gated_rms, nlos_rows, deweighted, dropped);
  EXPECT_GT(deweighted + dropped, nlos_rows / 2);
  EXPECT_LT(robust_rms, 0.8 * gated_rms);
}

TEST(GnssFilter, OutcomesAreCountedPerTypeAndReason) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 20);
  SppOptions spp;
  spp.systems = {"G", "E", "C"};  // GLONASS unsupported by configuration
  const std::vector<FilterEpoch> solution = run_filter(truth, {}, spp);
  const FilterEpoch& e = solution.back();
  ASSERT_EQ(e.status, FilterStatus::updated);
  int glonass = 0;
  for (const SatelliteOutcome& s : e.satellites) {
    if (s.sat.system != GnssSystem::glonass) continue;
    ++glonass;
    for (const Outcome o : s.outcome) EXPECT_EQ(o, Outcome::unavailable);
  }
  ASSERT_GT(glonass, 0);
  const MeasurementCounts& code = e.count(MeasurementType::pseudorange);
  EXPECT_EQ(code.unavailable, glonass);
  EXPECT_EQ(code.accepted() + code.rejected() + code.unavailable,
            static_cast<int>(e.satellites.size()));
  EXPECT_EQ(e.num_used, code.accepted());
  EXPECT_EQ(e.used_per_system[static_cast<size_t>(GnssSystem::glonass)], 0);
  EXPECT_GT(e.used_per_system[static_cast<size_t>(GnssSystem::beidou)], 3);
  EXPECT_FALSE(e.clock_estimated[clock_index(ClockSystem::glonass)]);
  // Satellites under the mask are masked for all three types.
  int masked = 0;
  for (const SatelliteOutcome& s : e.satellites) {
    if (s.of(MeasurementType::pseudorange) != Outcome::masked) continue;
    ++masked;
    EXPECT_EQ(s.of(MeasurementType::doppler), Outcome::masked);
    EXPECT_EQ(s.of(MeasurementType::tdcp), Outcome::masked);
  }
  EXPECT_EQ(masked, code.masked);
  EXPECT_GT(masked, 0);  // the simulator's mask is 10 degrees, SPP's 15
}

TEST(GnssFilter, RestartsFromSppAfterAGapAndAfterDivergence) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 100);
  // A gap: epochs 30-99 missing for 70 s.
  GnssFilter filter(*constellation().nav, SppOptions{}, GnssFilterOptions{});
  for (size_t i = 0; i < 30; ++i) filter.process(truth[i].epoch);
  const FilterEpoch after_gap = filter.process(truth[99].epoch);
  EXPECT_EQ(after_gap.status, FilterStatus::reinitialized);
  EXPECT_NE(after_gap.note.find("gap"), std::string::npos) << after_gap.note;
  EXPECT_LT((after_gap.position_ecef - truth[99].truth.antenna_ecef).norm(), 3.0);
  EXPECT_EQ(filter.reinitializations(), 1);
  // Divergence: a model that thinks the receiver is static drifts away from a car at 8.5 m/s
  // with tight process noise; the gate then rejects the pseudoranges and the filter restarts.
  GnssFilterOptions stubborn;
  stubborn.horizontal_acceleration_psd = 1e-8;
  stubborn.vertical_acceleration_psd = 1e-8;
  stubborn.use_doppler = false;
  stubborn.use_tdcp = false;
  stubborn.initial_velocity_sigma_mps = 1e-3;
  SppOptions no_velocity;
  no_velocity.velocity = false;
  GnssFilter diverging(*constellation().nav, no_velocity, stubborn);
  int restarts = 0;
  std::string note;
  for (size_t i = 0; i < 60; ++i) {
    const FilterEpoch e = diverging.process(truth[i].epoch);
    if (e.status == FilterStatus::reinitialized) {
      ++restarts;
      note = e.note;
    }
  }
  EXPECT_GE(restarts, 1);
  EXPECT_NE(note.find("most pseudoranges rejected"), std::string::npos) << note;
}

TEST(GnssFilter, SkipsEpochsOutOfOrderAndStartsOnlyFromAValidSpp) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 5);
  GnssFilter filter(*constellation().nav, SppOptions{}, GnssFilterOptions{});
  // Three satellites: no SPP, no start, no position.
  GnssEpoch few = truth[0].epoch;
  std::vector<SatelliteId> kept;
  std::vector<GnssObservation> observations;
  for (const GnssObservation& o : few.observations) {
    if (std::find(kept.begin(), kept.end(), o.sat) == kept.end()) {
      if (kept.size() == 3) continue;
      kept.push_back(o.sat);
    }
    observations.push_back(o);
  }
  few.observations = observations;
  const FilterEpoch none = filter.process(few);
  EXPECT_EQ(none.status, FilterStatus::no_solution);
  EXPECT_FALSE(none.valid());
  EXPECT_NE(none.note.find("too_few_satellites"), std::string::npos) << none.note;
  EXPECT_FALSE(filter.initialized());
  EXPECT_EQ(filter.process(truth[1].epoch).status, FilterStatus::initialized);
  EXPECT_EQ(filter.process(truth[1].epoch).status, FilterStatus::skipped);
  EXPECT_EQ(filter.process(truth[2].epoch).status, FilterStatus::updated);
}

// ---------------------------------------------------------------------------------------
// The solver

rtk::ObservationFile as_file(const std::vector<sim::GnssSimEpoch>& epochs) {
  rtk::ObservationFile file;
  for (const auto& e : epochs) file.epochs.push_back(e.epoch);
  return file;
}

TEST(GnssSolver, BothModesOneSolutionPerEpoch) {
  const std::vector<sim::GnssSimEpoch> truth = drive(clean_sky(), 60);
  rtk::ObservationFile file = as_file(truth);
  // An epoch with two satellites in the middle: no SPP position; the filter carries on.
  std::vector<GnssObservation> two;
  for (const GnssObservation& o : file.epochs[30].observations) {
    if (two.empty() || two.back().sat == o.sat || two.size() < 3) two.push_back(o);
  }
  file.epochs[30].observations = two;
  GnssSolverOptions options;
  options.iono_free = IonoFreeChoice::off;  // the bounds below are single-frequency figures
  options.mode = SolveMode::spp;
  Progress progress;
  const GnssSolveResult spp = solve_gnss(file, *constellation().nav, options, &progress);
  EXPECT_EQ(progress.fraction(), 1.0);
  options.mode = SolveMode::filter;
  const GnssSolveResult filter = solve_gnss(file, *constellation().nav, options);
  ASSERT_EQ(spp.solutions.size(), 60u);
  ASSERT_EQ(filter.solutions.size(), 60u);
  EXPECT_EQ(spp.summary.solutions, 59);
  EXPECT_FALSE(spp.solutions[30].valid);
  EXPECT_EQ(spp.solutions[30].status, "too_few_satellites");
  ASSERT_EQ(spp.summary.messages.size(), 1u);
  EXPECT_NE(spp.summary.messages[0].find("too_few_satellites 1"), std::string::npos)
      << spp.summary.messages[0];
  EXPECT_EQ(filter.summary.solutions, 60);
  EXPECT_EQ(filter.solutions[0].status, "initialized");
  EXPECT_EQ(filter.solutions[30].status, "updated");
  EXPECT_TRUE(filter.summary.messages.empty());
  double spp2 = 0.0, filter2 = 0.0;
  for (size_t i = 0; i < 60; ++i) {
    const GnssSolution& s = filter.solutions[i];
    EXPECT_EQ(s.mode, SolveMode::filter);
    EXPECT_EQ(s.t, truth[i].epoch.t);
    ASSERT_TRUE(s.valid);
    EXPECT_TRUE(s.has_velocity);
    EXPECT_EQ(s.num_used, s.count(MeasurementType::pseudorange).accepted());
    int per_system = 0;
    for (int n : s.used_per_system) per_system += n;
    EXPECT_EQ(per_system, s.num_used);
    // Geodetic, ENU velocity and sigmas are of the ECEF solution.
    EXPECT_LT((geo::geodetic_to_ecef(s.llh) - s.position_ecef).norm(), 1e-6);
    const Eigen::Matrix3d R = geo::rotation_enu_from_ecef(s.llh.latitude_deg, s.llh.longitude_deg);
    EXPECT_LT((R * s.velocity_ecef - s.velocity_enu).norm(), 1e-9);
    if (i >= 10) {
      // Epoch 30 has the Doppler of two satellites only.
      if (i != 30) {
        EXPECT_LT((s.velocity_enu - kVelocityEnu).norm(), 0.05) << i;
      }
      EXPECT_GT(s.position_std_enu.minCoeff(), 0.0);
      EXPECT_LT(s.position_std_enu.maxCoeff(), 5.0);
      filter2 += (s.position_ecef - truth[i].truth.antenna_ecef).squaredNorm();
      if (spp.solutions[i].valid)
        spp2 += (spp.solutions[i].position_ecef - truth[i].truth.antenna_ecef).squaredNorm();
    }
  }
  EXPECT_LT(filter2, spp2);
  // Summary totals are the sums of the epochs.
  int used = 0;
  for (const GnssSolution& s : filter.solutions) used += s.count(MeasurementType::tdcp).used;
  EXPECT_EQ(filter.summary.counts[static_cast<size_t>(MeasurementType::tdcp)].used, used);
}

TEST(GnssSolver, NavigationOfAnotherTimeGivesEmptyRowsAndAMessage) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  // Observations of 2005 with the simulator's 2024 ephemerides.
  const rtk::ObservationFile obs =
      rtk::read_rinex_obs(test::shared_data("gnss/geonet_0759_static/07590920.05o"));
  for (const SolveMode mode : {SolveMode::spp, SolveMode::filter}) {
    GnssSolverOptions options;
    options.mode = mode;
    const GnssSolveResult r = solve_gnss(obs, *constellation().nav, options);
    ASSERT_EQ(r.solutions.size(), obs.epochs.size());
    EXPECT_EQ(r.summary.solutions, 0);
    for (const GnssSolution& s : r.solutions) {
      EXPECT_FALSE(s.valid);
      EXPECT_EQ(s.position_ecef, Eigen::Vector3d::Zero());
    }
    ASSERT_FALSE(r.summary.messages.empty());
    EXPECT_NE(r.summary.messages[0].find("no broadcast ephemeris"), std::string::npos)
        << r.summary.messages[0];
  }
}

TEST(GnssSolver, OptionsFromYaml) {
  const Config config = Config::from_string(R"(
gnss_solve:
  mode: spp
  spp: {iono_free: true, mask: {min_elevation_deg: 10}}
  filter:
    horizontal_acceleration_psd: 0.01
    use_tdcp: false
    gate: {probability: 0.99}
    cycle_slip: {doppler_threshold_cycles: 0.3}
)",
                                            "solve.yaml");
  const GnssSolverOptions o = config.get<GnssSolverOptions>("gnss_solve");
  EXPECT_EQ(o.mode, SolveMode::spp);
  EXPECT_TRUE(o.spp.iono_free);
  EXPECT_EQ(o.spp.mask.min_elevation_deg, 10.0);
  EXPECT_EQ(o.filter.horizontal_acceleration_psd, 0.01);
  EXPECT_EQ(o.filter.vertical_acceleration_psd, 1.0);
  EXPECT_FALSE(o.filter.use_tdcp);
  EXPECT_EQ(o.filter.gate.probability, 0.99);
  EXPECT_EQ(o.filter.cycle_slip.doppler_threshold_cycles, 0.3);
  EXPECT_EQ(GnssFilterOptions{}.gate.probability, 0.999);
  EXPECT_THROW(Config::from_string("gnss_solve: {mode: rtk}\n", "bad.yaml")
                   .get<GnssSolverOptions>("gnss_solve"),
               Error);
  EXPECT_THROW(Config::from_string("gnss_solve: {filter: {tdcp: false}}\n", "bad.yaml")
                   .get<GnssSolverOptions>("gnss_solve"),
               Error);
}

TEST(GnssFilter, EpochCostWithThirtySatellites) {
  sim::GnssSimOptions o = clean_sky();
  o.systems = {"G", "E", "C"};
  const std::vector<sim::GnssSimEpoch> truth = drive(o, 60);
  GnssFilter filter(*constellation().nav, SppOptions{}, GnssFilterOptions{});
  for (size_t i = 0; i < 10; ++i) filter.process(truth[i].epoch);
  const auto start = std::chrono::steady_clock::now();
  int satellites = 0;
  for (size_t i = 10; i < truth.size(); ++i) {
    satellites += filter.process(truth[i].epoch).count(MeasurementType::pseudorange).accepted();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      static_cast<double>(truth.size() - 10);
  std::printf("filter epoch (SPP + RAIM + Doppler + TDCP + pseudorange), %.1f satellites: %.3f ms\n",
              satellites / static_cast<double>(truth.size() - 10), ms);
  // The issue's budget is 0.5 ms in a release build; this bound only catches gross regressions
  // in whatever build the tests run in, on a shared machine.
  EXPECT_LT(ms, 10.0);
}

// ---------------------------------------------------------------------------------------
// Real data, with RTKLIB's rnx2rtkp on the same files

using Accuracy = test::EnuAccuracy;
using AccuracyAccumulator = test::EnuErrorAccumulator;

Accuracy accuracy(const GnssSolveResult& result, const Eigen::Vector3d& truth) {
  AccuracyAccumulator acc(truth);
  for (const GnssSolution& s : result.solutions) {
    if (s.valid) acc.add(s.position_ecef, s.has_velocity ? &s.velocity_enu : nullptr);
  }
  return acc.result();
}

// rnx2rtkp single mode with the broadcast ionosphere and Saastamoinen; nullopt (with a
// message) when the tool is absent.
std::optional<Accuracy> rnx2rtkp(const std::string& obs, const std::string& nav,
                                 const std::string& options, const Eigen::Vector3d& truth) {
  if (!std::filesystem::exists("/usr/bin/rnx2rtkp")) {
    std::printf("rnx2rtkp not installed (Debian rtklib): no RTKLIB comparison\n");
    return std::nullopt;
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("livgo_gnss_filter_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string conf = (dir / "single.conf").string(), pos = (dir / "out.pos").string();
  std::ofstream(conf) << "pos1-posmode =single\npos1-ionoopt =brdc\npos1-tropopt =saas\n"
                      << "out-solformat =xyz\n"
                      << options;
  const std::string command = "/usr/bin/rnx2rtkp -k " + conf + " -o " + pos + " " + obs + " " +
                              nav + " > " + (dir / "log").string() + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  AccuracyAccumulator acc(truth);
  std::ifstream in(pos);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream fields(line);
    std::string date, time;
    Eigen::Vector3d xyz;
    if (fields >> date >> time >> xyz.x() >> xyz.y() >> xyz.z()) acc.add(xyz);
  }
  std::filesystem::remove_all(dir);
  return acc.result();
}

void print_row(const char* file, const char* name, const Accuracy& a) {
  std::printf("%-10s %-26s horizontal RMS %6.3f m  vertical RMS %6.3f m  3D %6.3f m  velocity "
              "RMS %7.4f m/s  epoch-to-epoch %7.4f m  (%d epochs)\n",
              file, name, a.horizontal_rms, a.vertical_rms, a.rms_3d(), a.velocity_rms,
              a.displacement_rms, a.epochs);
}

TEST(GnssSolverRealData, Geonet0759AgainstSppAndRtklib) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const std::string dir = test::shared_data("gnss/geonet_0759_static/");
  const rtk::Navigation nav = rtk::read_rinex_nav({dir + "07590920.05n"});
  const rtk::ObservationFile obs = rtk::read_rinex_obs(dir + "07590920.05o", &nav);
  const Eigen::Vector3d truth(-3976219.5082, 3382372.5671, 3652512.9849);
  // GPS alone in 2005: the 10-degree mask (see gnss_spp_test.cpp), for RTKLIB too.
  GnssSolverOptions options;
  options.spp.mask.min_elevation_deg = 10.0;
  options.mode = SolveMode::spp;
  const GnssSolveResult spp = solve_gnss(obs, nav, options);
  options.mode = SolveMode::filter;
  const GnssSolveResult filter = solve_gnss(obs, nav, options);
  const Accuracy s = accuracy(spp, truth), f = accuracy(filter, truth);
  print_row("GEONET", "livgo spp", s);
  print_row("GEONET", "livgo filter", f);
  const std::optional<Accuracy> rtklib =
      rnx2rtkp(dir + "07590920.05o", dir + "07590920.05n", "pos1-elmask =10\npos1-navsys =1\n",
               truth);
  if (rtklib) print_row("GEONET", "rnx2rtkp single", *rtklib);
  // Measured: spp 0.517 / 1.078 m; filter 0.417 / 0.214 m; rnx2rtkp 0.52 / 1.09 m.
  EXPECT_EQ(s.epochs, 120);
  EXPECT_EQ(f.epochs, 120);
  EXPECT_EQ(filter.summary.reinitializations, 0);
  EXPECT_EQ(filter.summary.clock_resets, 0);
  // The default (auto) stays on L1 here: L2 is semi-codeless P(Y) only.
  EXPECT_FALSE(tracks_civil_second_frequency(obs.epochs));
  EXPECT_FALSE(filter.summary.iono_free);
  EXPECT_LT(f.horizontal_rms, 0.9 * s.horizontal_rms);
  EXPECT_LT(f.vertical_rms, 0.5 * s.vertical_rms);
  EXPECT_LT(f.velocity_rms, 0.01);  // static; 30 s epochs without Doppler: TDCP only
  if (rtklib) {
    EXPECT_EQ(rtklib->epochs, 120);
    EXPECT_LE(s.rms_3d(), rtklib->rms_3d() + 0.01);  // the issue: spp no worse than RTKLIB
    EXPECT_LT(f.horizontal_rms, rtklib->horizontal_rms);
    EXPECT_LT(f.rms_3d(), 0.5 * rtklib->rms_3d());
  }
}

Eigen::Vector3d read_position(const std::string& path) {
  std::ifstream in(path);
  geo::Geodetic g;
  in >> g.latitude_deg >> g.longitude_deg >> g.height_m;
  EXPECT_TRUE(in) << path;
  return geo::geodetic_to_ecef(g);
}

// The Septentrio rover: navigation, observations, the surveyed marker (ECEF).
struct SeptentrioRover {
  std::string dir = test::shared_data("gnss/septentrio_static/");
  rtk::Navigation nav = rtk::read_rinex_nav({dir + "base.nav"});
  rtk::ObservationFile obs = rtk::read_rinex_obs(dir + "rover.obs", &nav);
  Eigen::Vector3d truth = read_position(dir + "rover_position.txt");
};

TEST(GnssSolverRealData, SeptentrioAgainstSppAndRtklib) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const SeptentrioRover rover;
  const std::string& dir = rover.dir;
  const rtk::Navigation& nav = rover.nav;
  const rtk::ObservationFile& obs = rover.obs;
  const Eigen::Vector3d& truth = rover.truth;
  GnssSolverOptions single;
  single.iono_free = IonoFreeChoice::off;
  single.mode = SolveMode::spp;
  const Accuracy spp_l1 = accuracy(solve_gnss(obs, nav, single), truth);
  single.mode = SolveMode::filter;
  const Accuracy filter_l1 = accuracy(solve_gnss(obs, nav, single), truth);
  // The issue: the error here is the 2024 ionosphere, which only the second frequency removes.
  GnssSolverOptions dual = single;
  dual.iono_free = IonoFreeChoice::on;
  dual.mode = SolveMode::spp;
  const Accuracy spp_if = accuracy(solve_gnss(obs, nav, dual), truth);
  dual.mode = SolveMode::filter;
  const GnssSolveResult filter = solve_gnss(obs, nav, dual);
  const Accuracy filter_if = accuracy(filter, truth);
  print_row("Septentrio", "livgo spp L1", spp_l1);
  print_row("Septentrio", "livgo filter L1", filter_l1);
  print_row("Septentrio", "livgo spp iono-free", spp_if);
  print_row("Septentrio", "livgo filter iono-free", filter_if);
  const std::optional<Accuracy> rtklib =
      rnx2rtkp(dir + "rover.obs", dir + "base.nav",
               "pos1-elmask =15\npos1-snrmask_r =on\npos1-snrmask_L1 =35,35,35,35,35,35,35,35,35\n"
               "pos1-navsys =61\n",
               truth);
  if (rtklib) print_row("Septentrio", "rnx2rtkp single", *rtklib);
  // Measured (QZSS used since its bit-0 health mask matches RTKLIB's): spp L1 2.52 / 0.93 m,
  // filter L1 2.55 / 0.96 m (the same ionospheric bias, smoothed); spp iono-free 0.58 / 1.42 m,
  // filter iono-free 0.55 / 1.19 m, velocity 0.013 m/s, epoch-to-epoch 6.5 mm; rnx2rtkp
  // 2.52 / 0.93 m.
  EXPECT_EQ(filter_if.epochs, 301);
  EXPECT_EQ(filter.summary.reinitializations, 0);
  // The default (auto) takes the second frequency here: L2C, L5, E5a/b, B2I/B3I are tracked.
  EXPECT_TRUE(tracks_civil_second_frequency(obs.epochs));
  GnssSolverOptions automatic;
  const GnssSolveResult by_default = solve_gnss(obs, nav, automatic);
  EXPECT_TRUE(by_default.summary.iono_free);
  EXPECT_EQ(accuracy(by_default, truth).horizontal_rms, filter_if.horizontal_rms);
  EXPECT_LT(filter_if.horizontal_rms, 0.5 * spp_l1.horizontal_rms);
  EXPECT_LT(filter_if.horizontal_rms, spp_if.horizontal_rms + 0.05);
  EXPECT_LT(filter_if.vertical_rms, spp_if.vertical_rms);
  EXPECT_LT(filter_if.velocity_rms, 0.02);
  EXPECT_LT(filter_if.displacement_rms, 0.01);
  EXPECT_LT(filter_l1.displacement_rms, 0.01);
  EXPECT_LT(filter_if.displacement_rms, 0.1 * spp_if.displacement_rms);
  if (rtklib) {
    EXPECT_EQ(rtklib->epochs, 301);
    EXPECT_LT(filter_if.horizontal_rms, 0.5 * rtklib->horizontal_rms);  // the issue's figure
  }
}

TEST(GnssSolverRealData, SeptentrioL1WithTheLevelledIonosphere) {
  // L1 codes, the ionosphere levelled by the L2/L5/E5 carriers (gnss/ionosphere_leveller):
  // the 2024 ionosphere's 2.5 m northward Klobuchar residual goes without the iono-free
  // combination's noise.
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const SeptentrioRover rover;
  const rtk::Navigation& nav = rover.nav;
  const rtk::ObservationFile& obs = rover.obs;
  const Eigen::Vector3d& truth = rover.truth;
  GnssSolverOptions options;
  options.iono_free = IonoFreeChoice::off;
  options.mode = SolveMode::spp;
  const Accuracy klobuchar = accuracy(solve_gnss(obs, nav, options), truth);
  options.levelled_ionosphere.enable = true;
  const Accuracy spp = accuracy(solve_gnss(obs, nav, options), truth);
  options.mode = SolveMode::filter;
  const Accuracy filter = accuracy(solve_gnss(obs, nav, options), truth);
  print_row("Septentrio", "livgo spp L1 levelled", spp);
  print_row("Septentrio", "livgo filter L1 levelled", filter);
  // Measured: spp 0.71 / 0.55 m, filter 0.95 / 0.70 m (Klobuchar: 2.52 / 0.93, 2.55 / 0.96).
  // The filter's epoch-to-epoch displacement is 7.6 cm RMS against Klobuchar's 2.7 mm: the
  // arcs' estimates switch on together after min_epochs (jumps of 1.08, 0.58, 0.32 m in
  // epochs 8-10); from epoch 15 on 1.3 cm RMS, median 4 mm.
  EXPECT_EQ(spp.epochs, 301);
  EXPECT_LT(spp.horizontal_rms, 0.4 * klobuchar.horizontal_rms);
  EXPECT_LT(spp.vertical_rms, klobuchar.vertical_rms);
  EXPECT_LT(filter.horizontal_rms, 0.5 * klobuchar.horizontal_rms);
  EXPECT_LT(filter.vertical_rms, klobuchar.vertical_rms);
}

}  // namespace
}  // namespace livgo::gnss
