#pragma once
// GNSS integrity building blocks (paper, "Hierarchical Integrity Monitoring"): the physical
// masks (C/N0, elevation), the chi-square gate r^T (H P H^T + V)^-1 r < chi2 of Mode A, and a
// per-track cycle-slip detector that says which carrier-phase tracks may be time-differenced.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/time.hpp"

namespace livgo::gnss {

// ---------------------------------------------------------------------------------------
// Masks

// YAML section `gnss_mask`.
struct MaskOptions {
  double min_cn0_dbhz = 35.0;
  double min_elevation_deg = 15.0;
  // Receivers that report no C/N0 (RINEX 2 files often carry none): keep or drop.
  bool reject_unknown_cn0 = false;
  void bind(ConfigSection& s);
};

enum class MaskResult : std::uint8_t { pass, low_cn0, low_elevation };

// C/N0 first (it needs no geometry), so an observation failing both counts as low_cn0.
MaskResult apply_mask(const MaskOptions& options, double cn0_dbhz, double elevation_rad);

struct MaskCounts {
  int passed = 0;
  int low_cn0 = 0;
  int low_elevation = 0;
  void add(MaskResult result);
  int rejected() const { return low_cn0 + low_elevation; }
};

// ---------------------------------------------------------------------------------------
// Chi-square

// P(X <= x) for X ~ chi2(dof) (regularised lower incomplete gamma, series / continued
// fraction).
double chi_square_cdf(double x, int dof);
// The x with chi_square_cdf(x, dof) = probability, probability in (0, 1), dof >= 1.
// Newton on the CDF with a bisection safeguard, to 1e-10 relative.
double chi_square_quantile(double probability, int dof);

// Thresholds for one probability, cached per dof (a filter asks for the same few every epoch).
class ChiSquareThresholds {
 public:
  explicit ChiSquareThresholds(double probability) : probability_(probability) {}
  double operator()(int dof);
  double probability() const { return probability_; }

 private:
  double probability_;
  std::vector<double> cache_;  // index dof; 0 = not computed
};

// YAML section `gnss_chi2`.
struct ChiSquareOptions {
  double probability = 0.99;
  void bind(ConfigSection& s);
};

struct GateResult {
  double statistic = 0.0;  // r^T S^-1 r
  double threshold = 0.0;  // chi2(probability, dof)
  int dof = 0;
  bool passed = false;  // statistic < threshold; false for an S that is not positive definite
};

// With the innovation covariance S given.
GateResult chi_square_gate(const Eigen::VectorXd& residual,
                           const Eigen::MatrixXd& innovation_covariance, double probability);
// S = H P H^T + V.
GateResult chi_square_gate(const Eigen::VectorXd& residual, const Eigen::MatrixXd& H,
                           const Eigen::MatrixXd& P, const Eigen::MatrixXd& V, double probability);

// ---------------------------------------------------------------------------------------
// Cycle slips

// YAML section `cycle_slip`.
struct CycleSlipOptions {
  bool use_lli = true;  // LLI bit 0 (lost lock) set: slip
  // Measured phase change against -(D_k + D_k+1)/2 dt (trapezoid: exact for a constant range
  // acceleration), after removing the receiver clock step common to all tracks (>= 3 tests).
  bool use_doppler = true;
  double doppler_threshold_cycles = 0.5;
  double doppler_max_interval_s = 2.0;  // longer gaps: the trapezoid is not trusted
  // Jump of lambda1 phi1 - lambda2 phi2 (geometry and clocks cancel; only the ionosphere
  // moves it, slowly). RTKLIB thresslip.
  bool use_geometry_free = true;
  double geometry_free_threshold_m = 0.05;
  // A track unseen for longer than this starts anew.
  double max_gap_s = 60.0;
  // The receiver clock step common to all tracks is always removed first (their median);
  // above this it is reported as a clock jump (u-blox steps its clock by 1 ms: code and phase
  // of every track jump by (c - rate) dt_jump, Doppler does not).
  double clock_jump_threshold_m = 1000.0;
  void bind(ConfigSection& s);
};

enum class TrackStatus : std::uint8_t { new_track, continuous, slipped };

// Why a track slipped (bit set).
constexpr std::uint8_t kSlipLli = 0x01;
constexpr std::uint8_t kSlipDoppler = 0x02;
constexpr std::uint8_t kSlipGeometryFree = 0x04;

struct TrackReport {
  SatelliteId sat;
  std::array<char, 2> code{{'1', 'C'}};
  TrackStatus status = TrackStatus::new_track;
  std::uint8_t causes = 0;
  double interval_s = 0.0;  // since the track's previous epoch (0 for a new track)
  // Discrepancies of the tests that ran (NaN when a test could not run).
  double doppler_discrepancy_cycles;
  double geometry_free_jump_m;
  TrackReport();
};

struct SlipReport {
  Time t;
  std::vector<TrackReport> tracks;  // every observation with a carrier phase, epoch order
  bool clock_jump = false;          // the step below exceeds clock_jump_threshold_m
  double clock_step_s = 0.0;        // common receiver clock step removed before the Doppler test
  int continuous = 0, slipped = 0, new_tracks = 0;

  const TrackReport* find(SatelliteId sat, std::array<char, 2> code) const;
  // True when the track is continuous since the previous epoch: TDCP may use it.
  bool is_continuous(SatelliteId sat, std::array<char, 2> code) const;
};

// Feed epochs in time order; each call compares with the previous epoch of every track.
// A slipped track's new phase becomes its reference, so TDCP restarts on the next epoch.
class CycleSlipDetector {
 public:
  explicit CycleSlipDetector(CycleSlipOptions options = {}) : options_(options) {}
  SlipReport update(const GnssEpoch& epoch);
  void reset() { tracks_.clear(); }

 private:
  struct Track {
    Time t;
    double phase_cycles = 0.0;
    double doppler_hz = 0.0;  // NaN when absent
    double frequency_hz = 0.0;
    // Geometry-free value against the satellite's primary track, and that track's code.
    double geometry_free_m = 0.0;  // NaN when not formed
    std::array<char, 2> primary_code{{' ', ' '}};
  };
  using Key = std::pair<SatelliteId, std::array<char, 2>>;

  CycleSlipOptions options_;
  std::map<Key, Track> tracks_;
};

}  // namespace livgo::gnss
