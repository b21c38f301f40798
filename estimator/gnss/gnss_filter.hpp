#pragma once
// The GNSS-only EKF of `livgo gnss solve --mode filter` (issue 5): antenna position and
// velocity (ECEF), one receiver clock bias per ClockSystem and a common clock drift, with a
// constant-velocity motion model. Each epoch, in order:
//
//   1. screening: the epoch's SPP with masks and RAIM (spp.hpp); its exclusions are carried
//      into the filter, and a valid SPP (re)initialises it;
//   2. prediction; the clocks are re-centred on the median pseudorange innovation when it is
//      large (a drift not yet known, or a receiver clock jump, which also adds clock noise);
//   3. Doppler, TDCP and pseudorange updates (measurement_models.hpp), each measurement gated
//      by the chi-square test of its innovation against the prior (chi_square_gate's test
//      with 1 dof, thresholds from ChiSquareThresholds), then a robust re-weighting (Huber,
//      with rejection of what stays far off: NLOS, multipath);
//   4. divergence monitoring: epochs where most pseudoranges fail the gate or the robust
//      step are counted; too many in a row restart from SPP.
//
// TDCP uses the fixed anchor of the paper: the previous posterior antenna position and clocks
// are constants of the model (never re-estimated). The anchor's error is, however, the error
// the prediction started from, so the update carries the covariance between the two (the
// prediction's cross-covariance with the previous posterior): the TDCP then constrains the
// displacement, as it measures, instead of pinning the absolute position to the anchor with
// millimetre confidence (which would freeze the filter at its first SPP error). The anchor
// error is taken along the current line of sight (the change of the line of sight between
// the epochs is noise), so the TDCP carries no absolute information either.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/time.hpp"
#include "estimator/gnss/integrity.hpp"
#include "estimator/gnss/measurement_models.hpp"
#include "estimator/gnss/satellite_geometry.hpp"
#include "estimator/gnss/spp.hpp"

namespace livgo::gnss {

// State layout: position (3), velocity (3), clock bias per ClockSystem (4, m), drift (1, m/s).
constexpr int kFilterStateSize = 11;
constexpr int kStatePosition = 0;
constexpr int kStateVelocity = 3;
constexpr int kStateClock = 6;
constexpr int kStateDrift = 10;
using FilterVector = Eigen::Matrix<double, kFilterStateSize, 1>;
using FilterMatrix = Eigen::Matrix<double, kFilterStateSize, kFilterStateSize>;

// YAML section `filter` of `gnss_solve`. SPP's options (signals, masks, atmosphere, noise,
// RAIM) are the filter's too: both see the same measurements.
struct GnssFilterOptions {
  // White acceleration noise of the constant-velocity model, (m/s^2)^2/Hz, split into the
  // local level: 1 suits a handheld or a car; a static antenna can take 1e-4.
  double horizontal_acceleration_psd = 1.0;
  double vertical_acceleration_psd = 1.0;
  // Receiver clock: white frequency noise common to every system's bias (m^2/s), random walk
  // of the drift (m^2/s^3), and of each system's offset from the others (m^2/s, small: the
  // inter-system biases are hardware delays).
  double clock_bias_psd = 1.0;
  double clock_drift_psd = 0.1;
  double inter_system_bias_psd = 1e-4;
  // Initial sigmas where the SPP gives none (no Doppler: velocity and drift unknown).
  double initial_velocity_sigma_mps = 10.0;
  double initial_drift_sigma_mps = 1000.0;  // crystal oscillators: several ppm
  double initial_clock_sigma_m = 30.0;
  double min_initial_position_sigma_m = 0.5;  // floor under SPP's own covariance

  bool use_doppler = true;
  bool use_tdcp = true;
  bool use_pseudorange = true;
  // Code errors (multipath, ionosphere and troposphere model errors) are correlated over
  // tens of seconds: weighting every epoch's pseudoranges as independent makes the filter
  // overconfident at high rates. The variance the update weights them with is multiplied by
  // max(1, tau / dt); the gate and the robust step use the variance itself.
  double code_correlation_time_s = 30.0;
  // TDCP: the modelled change of troposphere and ionosphere between the epochs is removed;
  // what the models miss (and multipath change) grows with the interval, m/s.
  double tdcp_rate_sigma_mps = 0.002;

  // Per-measurement innovation gate r^2 / (H P H^T + V) < chi2(1, probability).
  ChiSquareOptions gate{0.999};
  // Robust step (iteratively re-weighted update from the same prior): residuals after the
  // update beyond huber_threshold sigmas are down-weighted (Huber), beyond reject_threshold
  // sigmas dropped (NLOS). Sigma: of the noise model, times the epoch's robust scale (1.4826
  // MAD of the normalised residuals, between min_robust_scale and 1, from 6 rows up).
  bool robust = true;
  double huber_threshold = 2.5;
  double reject_threshold = 5.0;
  int robust_iterations = 5;
  double min_robust_scale = 0.25;

  // A common step of the pseudorange innovations above this (and beyond 5 sigmas of the
  // prediction) is a receiver clock jump: the clocks are shifted by the median innovation, m.
  double clock_jump_threshold_m = 100.0;
  // Divergence: an epoch is bad when at least 4 pseudoranges were available and fewer than
  // 4 were used or more than max_rejected_fraction were rejected.
  double max_rejected_fraction = 0.5;
  int max_bad_epochs = 5;  // consecutive bad epochs before restarting from SPP
  // Longest prediction: a longer gap between epochs restarts from SPP, and a longer span
  // without a pseudorange update drops the solution until the next valid SPP, s.
  double max_prediction_s = 60.0;

  CycleSlipOptions cycle_slip;
  void bind(ConfigSection& s);
};

enum class FilterStatus : std::uint8_t {
  no_solution,    // not initialised (no valid SPP yet, or dropped after a long outage)
  initialized,    // started from this epoch's SPP
  updated,        // predicted and updated with at least one measurement
  predicted,      // no measurement survived: the prediction
  reinitialized,  // diverged or lost too long: restarted from this epoch's SPP (see note)
  skipped,        // epoch not after the previous one: ignored
};
const char* to_string(FilterStatus status);

enum class MeasurementType : std::uint8_t { pseudorange, doppler, tdcp };

// What happened to one measurement of one satellite.
enum class Outcome : std::uint8_t {
  none,           // the satellite has no such measurement (or the type is switched off)
  used,           // full weight
  deweighted,     // used with a Huber weight below 1
  unavailable,    // unsupported system, no signal, no ephemeris, clock not yet initialised
  masked,         // C/N0, elevation or health
  raim,           // excluded by the epoch's SPP RAIM
  gate,           // failed the chi-square innovation gate
  robust,         // rejected by the robust step
  slip,           // TDCP: no slip-free track across the two epochs
};
const char* to_string(Outcome outcome);

struct MeasurementCounts {
  int used = 0, deweighted = 0, unavailable = 0, masked = 0, raim = 0, gate = 0, robust = 0,
      slip = 0;
  void add(Outcome outcome);
  void add(const MeasurementCounts& other);
  int accepted() const { return used + deweighted; }
  int rejected() const { return masked + raim + gate + robust; }
};

struct SatelliteOutcome {
  SatelliteId sat;
  std::array<Outcome, 3> outcome{{Outcome::none, Outcome::none, Outcome::none}};  // by type
  std::array<double, 3> innovation;  // prior innovation by type (NaN if not formed)
  std::array<double, 3> weight{{0.0, 0.0, 0.0}};  // final robust weight (0: not used)
  double elevation_rad = 0.0;
  SatelliteOutcome();
  Outcome of(MeasurementType type) const { return outcome[static_cast<size_t>(type)]; }
};

struct FilterEpoch {
  Time t;
  FilterStatus status = FilterStatus::no_solution;
  bool valid() const {
    return status != FilterStatus::no_solution && status != FilterStatus::skipped;
  }
  bool clock_reset = false;  // a receiver clock jump was detected and the clocks re-seeded
  std::string note;          // why the filter restarted, reset its clocks or skipped

  SppSolution spp;  // the epoch's screening solution

  // Posterior (the prediction for `predicted`).
  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();
  ClockBiases clock_bias_m = ClockBiases::Zero();
  std::array<bool, kNumClockSystems> clock_estimated{};
  double clock_drift_mps = 0.0;
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();

  std::array<MeasurementCounts, 3> counts;  // by MeasurementType
  const MeasurementCounts& count(MeasurementType type) const {
    return counts[static_cast<size_t>(type)];
  }
  int num_used = 0;                      // satellites whose pseudorange was used
  std::array<int, 7> used_per_system{};  // ... by GnssSystem
  std::vector<SatelliteOutcome> satellites;
  const SatelliteOutcome* find(SatelliteId sat) const;
};

// Feed epochs in time order. The navigation data must outlive the filter.
class GnssFilter {
 public:
  GnssFilter(const rtk::Navigation& navigation, SppOptions spp, GnssFilterOptions options);

  FilterEpoch process(const GnssEpoch& epoch);

  bool initialized() const { return initialized_; }
  const FilterVector& state() const { return x_; }
  const FilterMatrix& covariance() const { return P_; }
  int reinitializations() const { return reinitializations_; }
  void reset();

 private:
  // Covariances with the TDCP anchor [position (3), clocks (4)].
  static constexpr int kAnchorSize = 3 + kNumClockSystems;
  using AnchorCross = Eigen::Matrix<double, kFilterStateSize, kAnchorSize>;
  using AnchorMatrix = Eigen::Matrix<double, kAnchorSize, kAnchorSize>;
  struct Candidate;
  struct AnchorSatellite {
    GnssObservation observation;  // the signal TDCP differences
    SatelliteAtTransmission satellite;
    AtmosphereDelays atmosphere;  // at the anchor position
  };

  void initialize(const SppSolution& spp);
  void predict(double dt, AnchorCross& anchor_cross);
  std::vector<Candidate> candidates(const GnssEpoch& epoch, const SppSolution& spp,
                                    FilterEpoch& out) const;
  void seed_clocks(std::vector<Candidate>& candidates, FilterEpoch& out,
                   AnchorCross& anchor_cross);
  void update_doppler(std::vector<Candidate>& candidates, const SppSolution& spp,
                      FilterEpoch& out, AnchorCross& anchor_cross);
  void update_tdcp(std::vector<Candidate>& candidates, const SlipReport& slips, double dt,
                   FilterEpoch& out, const AnchorCross& anchor_cross);
  void update_pseudorange(std::vector<Candidate>& candidates, double dt, FilterEpoch& out);
  void store_anchor(const std::vector<Candidate>& candidates);
  void fill_output(FilterEpoch& out) const;

  const rtk::Navigation& navigation_;
  SppOptions spp_options_;
  std::vector<SignalId> second_signals_;  // spp_options_.second_signals, parsed
  GnssFilterOptions options_;
  ChiSquareThresholds gate_thresholds_;
  CycleSlipDetector slips_;

  bool initialized_ = false;
  bool ever_initialized_ = false;  // a later start is a re-initialisation
  Time t_;
  FilterVector x_ = FilterVector::Zero();
  FilterMatrix P_ = FilterMatrix::Zero();
  std::array<bool, kNumClockSystems> clock_initialized_{};
  int bad_epochs_ = 0;
  Time last_pseudorange_update_;
  int reinitializations_ = 0;

  // The TDCP anchor: the previous posterior and its satellites.
  bool have_anchor_ = false;
  TdcpAnchor anchor_;
  AnchorMatrix anchor_covariance_ = AnchorMatrix::Zero();
  std::array<bool, kNumClockSystems> anchor_clock_initialized_{};
  std::map<SatelliteId, AnchorSatellite> anchor_satellites_;
};

}  // namespace livgo::gnss
