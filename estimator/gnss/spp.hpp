#pragma once
// Single point positioning by weighted least squares (Gauss-Newton from the earth's centre or
// a given guess, as RTKLIB's pntpos): antenna position plus one receiver clock per ClockSystem
// present, broadcast ionosphere (or the iono-free combination), Saastamoinen troposphere,
// C/N0 and elevation masks, then RAIM (paper, "GNSS Internal Integrity Check"): while the
// weighted residuals fail the chi-square test, the satellite with the largest normalised
// residual is excluded and the solution recomputed, until the set passes or too few remain.
// A second least squares gives the velocity and clock drift from Doppler, with the same
// exclusion.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/integrity.hpp"
#include "estimator/gnss/measurement_models.hpp"

namespace livgo::gnss {

// YAML section `spp` (masks, atmosphere and noise nested under it).
struct SppOptions {
  // RINEX letters of the systems to use.
  std::vector<std::string> systems{"G", "R", "E", "C", "J"};
  // Code signals per satellite in order of preference ("G1C" = GPS 1C). BeiDou's broadcast
  // clock refers to B3I, and the adapter knows the group delays of B1I/B2I/B3I only, so
  // B1C (1X/1P) is not listed.
  std::vector<std::string> signals{"G1C", "G1W", "G1P", "G1X", "R1C", "R1P", "E1C", "E1X",
                                   "E1B", "C2I", "C2X", "C6I", "C7I", "J1C", "J1X"};
  // With iono_free, the second signal of the pair, in order of preference.
  bool iono_free = false;
  std::vector<std::string> second_signals{"G2W", "G2L", "G2X", "G5Q", "G5X", "R2C", "R2P", "E5Q",
                                          "E5X", "E7Q", "E7X", "C7I", "C6I", "J2L", "J5Q"};
  // The velocity from the iono-free combination of the code signal's Doppler and that of the
  // first of second_signals with one (make_doppler_term): a single carrier's Doppler carries
  // the ionosphere's rate of change (mm/s per satellite for minutes). Independent of iono_free
  // (the codes); also the GNSS-only filter's Doppler rows. Off: on the simulator's four logs
  // it takes the mean velocity error from 1.5-3.8 mm/s north to within 0.4 mm/s but triples the
  // per-epoch noise (north RMS 5.6-9.3 -> 17-24 mm/s, up 15-29 -> 47-87 mm/s); the fusion's
  // Doppler rows, which the odometry averages, take it (gnss.doppler_iono_free).
  bool doppler_iono_free = false;
  // Pseudoranges outside this window are not GNSS ranges (RTKLIB reads Septentrio's "X1"
  // channel-number column of RINEX 3 as a C1X code of a few metres).
  double min_pseudorange_m = 1.0e7;
  double max_pseudorange_m = 6.0e7;
  MaskOptions mask;
  AtmosphereOptions atmosphere;
  NoiseOptions noise;
  // Variances added to the noise model, as pntpos: ephemeris (URA), code bias, and the model
  // errors of the broadcast ionosphere (fraction of the delay) and Saastamoinen (zenith).
  double code_bias_sigma_m = 0.3;                    // RTKLIB ERR_CBIAS
  double iono_error_fraction = 0.5;                  // ERR_BRDCI
  double tropo_error_zenith_m = 0.3;                 // ERR_SAAS, mapped by 1/(sin el + 0.1)
  double max_ephemeris_variance_m2 = 300.0 * 300.0;  // MAX_VAR_EPH: worse is unhealthy

  int max_iterations = 10;
  double convergence_m = 1e-4;

  bool raim = true;
  double raim_probability = 0.999;  // chi-square of the weighted residuals (valsol uses 0.999)
  int min_redundancy = 1;           // measurements minus unknowns that must remain after exclusion
  int max_exclusions = 10;
  double max_gdop = 30.0;

  bool velocity = true;  // Doppler velocity and clock drift

  void bind(ConfigSection& s);
};

enum class SppStatus : std::uint8_t {
  ok,
  too_few_satellites,  // fewer usable satellites than unknowns
  not_converged,
  raim_failed,   // the residuals fail the test and no further exclusion is possible
  bad_geometry,  // GDOP above max_gdop or singular normal equations
};
const char* to_string(SppStatus status);

// Why a satellite is not in the solution.
enum class Exclusion : std::uint8_t {
  none,                // used
  unsupported_system,  // not in options.systems, or no receiver clock state (SBAS, IRNSS)
  no_signal,           // none of the configured signals with a plausible pseudorange and a
                       // frequency
  no_ephemeris,
  unhealthy,  // broadcast health flag, or ephemeris variance above the limit
  low_cn0,
  low_elevation,
  raim,
};
const char* to_string(Exclusion exclusion);

struct ExclusionCounts {
  int unsupported_system = 0, no_signal = 0, no_ephemeris = 0, unhealthy = 0, low_cn0 = 0,
      low_elevation = 0, raim = 0;
  int doppler_raim = 0;  // excluded from the velocity solution only
  void add(Exclusion exclusion);
};

struct SppSatellite {
  SatelliteId sat;
  Exclusion exclusion = Exclusion::none;
  CodeMeasurement code;                           // the measurement used (or that would have been)
  // The satellite at transmission for `code` (set once computed), so that later stages of the
  // same epoch need not recompute it.
  std::optional<SatelliteAtTransmission> satellite;
  double azimuth_rad = 0.0, elevation_rad = 0.0;  // at the final position (0 if not computed)
  // Of the final solution (NaN for a satellite not in it).
  double residual_m;
  double variance_m2;
  double normalized_residual;  // |r| / sigma of the residual
  double doppler_residual_mps;
  bool doppler_used = false;
  SppSatellite();
};

struct Dop {
  double gdop, pdop, hdop, vdop;  // NaN when not computed
  Dop();
};

struct SppSolution {
  Time t;
  SppStatus status = SppStatus::too_few_satellites;
  bool valid() const { return status == SppStatus::ok; }

  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  ClockBiases clock_bias_m = ClockBiases::Zero();  // c dt_r, m; 0 for systems absent
  std::array<bool, kNumClockSystems> clock_estimated{};
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  int iterations = 0;  // Gauss-Newton iterations of the final fit

  bool has_velocity = false;
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0.0;
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
  GateResult velocity_test;

  Dop dop;
  GateResult raim_test;  // chi-square of the final set's weighted residuals
  int num_used = 0;
  std::array<int, 7> used_per_system{};  // indexed by GnssSystem
  ExclusionCounts exclusions;
  std::vector<SatelliteId> raim_excluded;  // in exclusion order
  std::vector<SppSatellite> satellites;    // every satellite of the epoch, sorted

  const SppSatellite* find(SatelliteId sat) const;
};

// A signal of a list like spp.signals ("G1C": GPS 1C). Throws Error naming `key` (the list's
// option name) for an entry that is not one.
struct SignalId {
  GnssSystem system;
  std::array<char, 2> code;
};
std::vector<SignalId> parse_signals(const std::vector<std::string>& list, const char* key);

// The first signal in `priority` a satellite's observations hold with a plausible pseudorange,
// other than `skip`: SPP's choice of the code it uses (and of the iono-free pair's second).
const GnssObservation* pick_signal(const std::vector<const GnssObservation*>& observations,
                                   const std::vector<SignalId>& priority, const SppOptions& options,
                                   const GnssObservation* skip = nullptr);
// pick_signal over the observations of `primary`'s satellite in `epoch`, `primary` skipped:
// the second signal of its iono-free pair (the Doppler's, where the code's was not needed).
const GnssObservation* second_signal(const GnssEpoch& epoch, const GnssObservation& primary,
                                     const std::vector<SignalId>& priority,
                                     const SppOptions& options);

// The pseudorange term SPP and the filters stack: `atmosphere`'s delays with the ionosphere of
// ionosphere_correction (Klobuchar's, combined with a levelled estimate where the code has
// one), weighted as RTKLIB's varerr plus the pntpos extras: noise model, ephemeris (URA),
// group delay, and the ionosphere's and troposphere model's errors.
std::optional<PseudorangeTerm> pseudorange_term(const SppOptions& options,
                                                const CodeMeasurement& code,
                                                const SatelliteAtTransmission& satellite,
                                                double elevation_rad,
                                                const AtmosphereDelays& atmosphere);

// One epoch. `initial_position` (ECEF) speeds up convergence and lets the elevation mask act
// from the first iteration; without it the solver starts at the earth's centre.
SppSolution solve_spp(const GnssEpoch& epoch, const rtk::Navigation& navigation,
                      const SppOptions& options,
                      const std::optional<Eigen::Vector3d>& initial_position = std::nullopt);

// |r_i| / sqrt((V - H (H^T V^-1 H)^-1 H^T)_ii): the residuals of a weighted least-squares fit
// normalised by their own standard deviation (Baarda's w-test). `variance` is diag V.
Eigen::VectorXd normalized_residuals(const Eigen::MatrixXd& H, const Eigen::VectorXd& residual,
                                     const Eigen::VectorXd& variance);

// DOPs from look angles (ENU line-of-sight rows) and the ClockSystem of each satellite.
Dop dilution_of_precision(const std::vector<rtk::AzEl>& looks,
                          const std::vector<ClockSystem>& clocks);

}  // namespace livgo::gnss
