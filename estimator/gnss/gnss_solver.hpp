#pragma once
// The GNSS-only solver behind `livgo gnss solve`: a whole observation file, epoch by epoch, in
// `spp` mode (per-epoch least squares after masks and RAIM) or `filter` mode (the EKF of
// gnss_filter.hpp). One solution per epoch, with or without a position, so that availability
// can be counted. No file I/O: the command reads and writes.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/progress.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "core/time.hpp"
#include "estimator/gnss/gnss_filter.hpp"
#include "estimator/gnss/ionosphere_leveller.hpp"
#include "estimator/gnss/spp.hpp"

namespace livgo::gnss {

enum class SolveMode : std::uint8_t { spp, filter };
const char* to_string(SolveMode mode);

// Whether pseudoranges are the iono-free combination of two frequencies.
//   automatic: when the receiver tracks civil signals on a second frequency
//     (tracks_civil_second_frequency): modern dual-frequency receivers, where the ionosphere
//     (metres) dominates; semi-codeless P(Y) alone (GPS "2W"/"2P", GLONASS "2P": older geodetic
//     receivers) stays single-frequency, its noise tripled by the combination costs more
//     than the broadcast model's residual at SPP level (GEONET 0759: 0.52 m horizontal
//     single-frequency, 1.06 m iono-free).
//   on / off: as said, whatever spp.iono_free says; under auto, spp.iono_free = true means on.
enum class IonoFreeChoice : std::uint8_t { automatic, on, off };

// True when at least half of the satellites in the first `epochs` epochs carry a civil
// second-frequency signal (GPS/QZSS L2C or L5, GLONASS L2 C/A, any Galileo E5/E6, BeiDou
// B2/B3).
bool tracks_civil_second_frequency(const std::vector<GnssEpoch>& epochs, size_t epochs_to_look = 10);

// YAML section `gnss_solve`.
struct GnssSolverOptions {
  SolveMode mode = SolveMode::filter;
  IonoFreeChoice iono_free = IonoFreeChoice::automatic;
  SppOptions spp;            // screening of both modes
  GnssFilterOptions filter;  // filter mode only
  IonosphereLevellerOptions levelled_ionosphere;  // single-frequency codes only
  void bind(ConfigSection& s);
};

struct GnssSolution {
  Time t;  // the epoch's receiver time tag, GPST
  SolveMode mode = SolveMode::filter;
  bool valid = false;  // has a position
  // spp: SppStatus names; filter: FilterStatus names.
  std::string status;
  std::string note;  // re-initialisation, clock jump, why there is no solution

  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  geo::Geodetic llh;
  Eigen::Vector3d position_std_enu = Eigen::Vector3d::Zero();  // sigma east, north, up, m
  bool has_velocity = false;
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_enu = Eigen::Vector3d::Zero();
  ClockBiases clock_bias_m = ClockBiases::Zero();
  std::array<bool, kNumClockSystems> clock_estimated{};
  double clock_drift_mps = 0.0;

  int num_used = 0;      // satellites whose pseudorange is in the solution
  int num_rejected = 0;  // satellites screened out: masks, health, RAIM, gate, robust step
  std::array<int, 7> used_per_system{};  // by GnssSystem
  ExclusionCounts spp_exclusions;        // the epoch's SPP screening
  // Measurements by type (pseudorange, Doppler, TDCP) and outcome; spp mode fills the
  // pseudorange and Doppler counts from its own fit.
  std::array<MeasurementCounts, 3> counts;
  const MeasurementCounts& count(MeasurementType type) const {
    return counts[static_cast<size_t>(type)];
  }
};

struct GnssSolveSummary {
  bool iono_free = false;  // the pseudoranges were iono-free combinations
  // Single-frequency codes with the carrier-levelled ionosphere: satellite arcs it levelled
  // (-1: off or iono-free).
  int levelled_arcs = -1;
  int epochs = 0;
  int solutions = 0;  // epochs with a position
  int reinitializations = 0;
  int clock_resets = 0;
  ExclusionCounts spp_exclusions;
  std::array<MeasurementCounts, 3> counts;
  // Plain-language diagnoses for the user (no ephemeris for the observations, too few
  // satellites throughout, ...); empty when nothing stands out.
  std::vector<std::string> messages;
};

struct GnssSolveResult {
  std::vector<GnssSolution> solutions;  // one per epoch, in order
  GnssSolveSummary summary;
};

// `progress` (optional) reports the fraction of epochs done; `cancel` is polled per epoch.
GnssSolveResult solve_gnss(const rtk::ObservationFile& observations,
                           const rtk::Navigation& navigation, const GnssSolverOptions& options,
                           Progress* progress = nullptr, const CancelToken* cancel = nullptr);

// One epoch's SPP as a solution (spp mode), and a filter epoch as one (filter mode).
GnssSolution solution_from_spp(const SppSolution& spp);
GnssSolution solution_from_filter(const FilterEpoch& epoch);

}  // namespace livgo::gnss
