#pragma once
// Tightly coupled GNSS for the ESIKF (paper, "Preprocess", "GNSS Update", "Hierarchical
// Integrity Monitoring"). One object per run; the Estimator feeds it and calls it at the
// right times, it never does I/O.
//
// Before the georeference is known (bootstrap):
//   every GNSS epoch goes through the GNSS-only filter (SPP + RAIM, Doppler, TDCP), and every
//   LIVO frame is recorded; once the platform has moved enough, DTW on the speed sequences
//   gives the GNSS-to-LIVO time offset, then least squares gives E_R_G, E_p_G and the lever
//   arm (time_calibration.hpp, enu_alignment.hpp). Failed attempts keep their reason.
// After: the alignment is refined as the run goes on (see refine_alignment), and each epoch
//   (at its LIVO time, offset removed) is screened by SPP + RAIM, and its
//   pseudorange, Doppler and TDCP rows go through the dual-mode rejection (Mode A: chi-square
//   against the LIVO prior when the smoothed lambda_min is at or above the threshold; Mode B:
//   all RAIM passed) into the iterated update.
#include <Eigen/Core>
#include <array>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/ephemeris.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/esikf/iterated_update.hpp"
#include "estimator/esikf/state.hpp"
#include "estimator/fusion/enu_alignment.hpp"
#include "estimator/fusion/gnss_update_model.hpp"
#include "estimator/fusion/lever_arm_calibration.hpp"
#include "estimator/fusion/time_calibration.hpp"
#include "estimator/gnss/gnss_filter.hpp"
#include "estimator/gnss/ionosphere_leveller.hpp"
#include "estimator/gnss/spp.hpp"

namespace livgo::fusion {

enum class Rejection : std::uint8_t {
  dual,  // Mode A / Mode B by the degeneracy measure (the paper)
  chi2,  // always Mode A
  // No degeneracy-dependent rejection: always Mode B, everything RAIM passed (the paper's
  // "w/o rejection"; RAIM is the GNSS's internal check, the first level of the hierarchy).
  // No safety gate either (mode_b_gate_sigmas): the urban drive diverges to kilometres.
  none,
};
const char* to_string(Rejection rejection);

// The fusion's GNSS-only filter defaults: gnss::GnssFilterOptions with a 1 s code correlation
// (see GnssFusionOptions::bootstrap_filter).
inline gnss::GnssFilterOptions fusion_filter_options() {
  gnss::GnssFilterOptions o;
  o.code_correlation_time_s = 1.0;
  return o;
}

// YAML section `gnss`.
struct GnssFusionOptions {
  bool enable = false;
  bool use_doppler = true;
  // The Doppler rows as the iono-free combination of two signals' Doppler where a satellite
  // has a second one (noise about 3x for L1/L2): one signal's Doppler carries the rate of the
  // ionosphere's change, which no model here predicts (millimetres per second per satellite,
  // steady for minutes: a velocity bias the rows then pull the state with). Single-frequency
  // receivers keep the one signal's rows.
  bool doppler_iono_free = true;
  bool use_tdcp = true;
  // The TDCP anchor (the previous epoch's antenna and clocks) keeps its uncertainty and its
  // correlation with the state, carried through propagation and the LiDAR updates (a Schmidt
  // consider block): TDCP then constrains the displacement since the anchor, not the absolute
  // position. false: the anchor is exact (the paper's fixed anchor); every epoch then collapses
  // the position covariance to the phase noise, and pseudoranges barely move it afterwards.
  bool tdcp_anchor_uncertainty = true;
  bool use_pseudorange = true;
  Rejection rejection = Rejection::dual;
  // Mode A's per-measurement gate, chi-square (1 dof) probability.
  double chi2_probability = 0.999;
  // Mode B's only gate: innovations beyond this many sigmas of the prior are impossible, not
  // information (<= 0: none, the paper's Mode B as written).
  double mode_b_gate_sigmas = 10.0;
  // lambda_th on the smoothed position lambda_min; <= 0: the `degeneracy` section's threshold.
  double mode_threshold = 0.0;
  // Mode A rejects measurements against the LIVO prior; when it rejects more than this
  // fraction of an epoch's pseudoranges for max_rejecting_epochs in a row the prior is the
  // suspect (drift), and the epoch is taken in Mode B.
  double max_rejected_fraction = 0.6;
  int max_rejecting_epochs = 20;
  // How late a GNSS epoch may arrive after its time (the LiDAR frames wait this long).
  double max_latency_s = 0.2;
  // Bootstrap: how often an initialisation is attempted, and how much GNSS history is kept.
  double init_retry_s = 2.0;
  double bootstrap_window_s = 120.0;
  // A common pseudorange innovation above this is a receiver clock jump: clocks re-seeded, m.
  double clock_reseed_m = 50.0;
  double clock_reseed_sigma_m = 10.0;
  // After the georeference the GNSS-only filter keeps running, and E_T_G and the lever arm
  // are re-solved every refine_every_s over the whole run so far (one sample per
  // refine_sample_s): the first alignment rests on the first seconds' GNSS errors and a short
  // path (yaw), and the LiDAR map, built in G, holds the state where that alignment put it.
  bool refine_alignment = true;
  // E_R_G's tilt: true, a yaw about the filter's current gravity (the GNSS rows say nothing
  // about the tilt, which the LiDAR-inertial odometry is better at); false, the tilt of the
  // last alignment, which makes every Doppler and pseudorange row pull the gravity estimate
  // (hence the map) to it. Measured (seed 1, no alignment): urban 300 s ENU 0.65/0.05 m
  // horizontal/vertical with true, 0.85/0.38 m with false; ATE 0.38 vs 0.63 m; UAV equal.
  bool follow_gravity = true;
  // With follow_gravity: the GNSS rows' Jacobian carries E_R_G's dependence on the gravity
  // (AntennaGeometry::ecef_R_level), so positions far from G's origin correct the gravity's
  // tilt; false holds the map's level fixed within each update (the gravity columns zero).
  // Off: it does what it says on the UAV flight (the antenna in use, up to 4.0 m high on the
  // first straight, stays within 1.4 m; its vertical RMSE 1.37 -> 0.42 m) but the output does
  // not improve (ENU 0.61 -> 0.62 m, ATE 0.44 -> 0.45 m) and urban gets worse (0.64 -> 1.00 m,
  // ATE 0.11 -> 0.23 m: its NLOS-biased pseudoranges tilt the gravity), seed 1.
  bool observe_gravity_tilt = false;
  double refine_every_s = 10.0;
  // The refinement's samples pair the GNSS-only filter's positions with the state's p, which
  // the fusion's own pseudoranges hold: where the two solutions differ (urban: the fused one
  // 0.2-0.4 m lower) every refinement moves E_p_G by part of it and the pseudoranges pull the
  // state back through the map offset, a loop (the current pose's ENU height -0.2 m per
  // refinement over the first 80 s) that the smoother spreads as a bend. true: the samples take
  // p - map_offset (the pose the LiDAR holds), which ends the loop and leaves the fused
  // solution's own offset in the map offset. Measured (seed 1, ENU / ATE m, false -> true):
  // urban 0.311 / 0.112 -> 0.724 / 0.082 (the shape better than LIO's 0.112, the height 0.68 m
  // low, the fused solution's own: `livgo gnss solve --levelled-ionosphere` on the same log
  // is +0.15 m high on average, so the fusion's pseudoranges hold the state about 0.8 m below
  // what the same codes give alone), urban seed 2 0.274 / 0.074 -> 0.642 / 0.068, campus 0.325
  // / 0.034 -> 0.290 / 0.051, open 0.156 / 0.103 -> 0.289 / 0.143, UAV 0.324 / 0.195 -> 0.873
  // / 0.288. So off: with the loop the GNSS-only filter's height reached the output. Why the
  // fused pseudoranges sit lower is not found.
  bool refine_on_map_pose = false;
  double refine_sample_s = 1.0;
  // The time offset too, over the last time_window_s (by the velocity vectors, else by the
  // speed DTW as at the start): the first calibration
  // reads the odometry's speed while it starts, when LIO lags (54 ms on the urban drive's
  // first 30 s against 2 ms later).
  bool refine_time_offset = true;
  double time_window_s = 60.0;
  double time_refine_ratio = 0.8;

  // The LiDAR map is built by the state itself, so its points hold the pose to the map, not to
  // ENU: the pseudoranges, a few rows against thousands, could not pull the state back to
  // where the GNSS puts it, and the fused position kept the alignment's error and the map's
  // drift. With a map offset state (NavState::map_offset) the LiDAR observes p - m, the GNSS
  // p, and m random-walks at these rates, m/sqrt(s): how fast the map may drift from ENU
  // while the LiDAR is degenerate (smoothed lambda_min below degeneracy.threshold: the pose
  // dead-reckons and lays down its map where it thinks it is), times
  // map_offset_walk_structured_scale otherwise (a structured scene keeps re-observing its map;
  // the urban drive's odometry holds 0.11 m over 3 km, and letting its map follow NLOS-laden
  // pseudoranges at 0.01 m/sqrt(s) throughout took its ATE from 0.12 to 0.78 m).
  // 0.02 from a sweep on the simulator's logs (seed 1; degenerate-only walk, ENU 3D / ATE m):
  // campus 1.12 / 0.86 -> 0.81 / 0.25, open 0.42 / 0.22 -> 0.42 / 0.19, urban unchanged; but
  // campus's corridor makes it chaotic (0.015: 1.06 / 0.47, 0.05: 2.16 / 1.51). The UAV preset
  // keeps the vertical at 0 (see config/presets/uav.yaml).
  double map_offset_walk_horizontal_m = 0.02;
  double map_offset_walk_vertical_m = 0.02;
  double map_offset_walk_structured_scale = 0.0;
  // The map laid down along a direction the LiDAR does not hold (a corridor's axis, flat
  // ground's horizontal) is placed where the dead-reckoned pose thinks it is, so its offset
  // from G carries the pose's error there: after every frame, position-information
  // eigen-directions below this (m^-2; every direction on a frame without a LiDAR update)
  // give the map offset the position's error (esikf::tie_map_offset_to_position). Then a
  // GNSS fix after a corridor moves the pose and the map it laid together, where the walk
  // above gave the map a few centimetres of freedom against metres of dead reckoning.
  // 0: off (the walk alone).
  double map_offset_follow_information = 0.0;
  // After the georeference, the LiDAR's weak-direction floor (PointToPlaneOptions::
  // min_information) is at least this, m^-2: with GNSS to hold the absolute position, a
  // corridor's axis at 1000-2000 m^-2 is better left to the IMU, the fixes after it and the
  // smoother than to plane-fit noise that claims centimetres while the speed reads 2.5 % low
  // (the campus walk: the filter sure of a pose 2-3 m off, the fixes after the corridor gated).
  // The LIO alone keeps its own floor. 0: off.
  double lidar_min_information = 0.0;

  gnss::SppOptions spp;                     // screening (masks, RAIM), bootstrap and updates
  // GNSS-only filter before the georeference (and, with refine_alignment, the positions the
  // alignment is refined on); its code_correlation_time_s also weights the fusion's own
  // pseudorange rows. 1 s here against gnss_solve's 30 s: with 30 s at 10 Hz every epoch's
  // codes count 1/300, so the filter kept its first SPP fix for tens of seconds (urban seed 2:
  // a first fix 2.6 m high, the georeference 2.5 m high, the run's ENU 2.03 m), while the
  // simulated receiver's raw code (as u-blox RAWX, not carrier-smoothed) is white from epoch
  // to epoch to 1-2 m. ENU / ATE on the simulator's logs: README "GNSS fusion". A receiver
  // that smooths its code with the carrier wants the long correlation back.
  gnss::GnssFilterOptions bootstrap_filter = fusion_filter_options();
  // Every epoch, before anything else: single-frequency codes corrected by the ionosphere the
  // second frequency's carrier levels (on the simulator's logs ENU 0.92 -> 0.56 m on campus,
  // 0.64 -> 0.40 urban, 0.42 -> 0.32 UAV; README "GNSS fusion").
  gnss::IonosphereLevellerOptions levelled_ionosphere = gnss::enabled_leveller_options();
  TimeCalibrationOptions time_calibration;
  AlignmentOptions alignment;
  LeverArmCalibrationOptions lever_arm_calibration;  // reported; used by the updates with apply
  void bind(ConfigSection& s);
};

// The result of the initialisation: what maps the LIVO world G to the earth.
struct Georeference {
  geo::Geodetic enu_origin;
  double time_offset_s = 0.0;  // t_gnss - t_livo
  TimeOffsetEstimate time_calibration;
  AlignmentResult alignment;  // E_R_G, E_p_G, lever arm and their covariance
  // The lever arm from the Doppler velocities in turns since the georeference
  // (lever_arm_calibration.hpp): reported; the updates use alignment.lever_arm.
  LeverArmEstimate lever_arm_from_velocity;
  Time initialized_at;        // LIVO time
  // The bootstrap's samples (GNSS-only positions with the LIVO poses), by LIVO time: the newest
  // is the fix the state is conditioned on, all of them the outputs' smoothing of the span
  // before the georeference (bootstrap_smoother.hpp).
  std::vector<std::pair<Time, AlignmentSample>> bootstrap_samples;
  // What condition_on_fix did to the state (G, m) and the state's time then: frames up to
  // this time were produced before the georeference.
  Eigen::Vector3d fix_correction_G = Eigen::Vector3d::Zero();
  Time conditioned_at;
};

enum class FusionMode : std::uint8_t { none, A, B };
const char* to_string(FusionMode mode);

// What happened to one GNSS epoch after the georeference.
struct GnssEpochReport {
  Time t_gnss;  // receiver tag
  Time t_livo;  // where the update was applied
  FusionMode mode = FusionMode::none;
  bool mode_forced_b = false;  // Mode A rejected too much for too long
  double lambda_min = 0.0;     // smoothed position lambda_min at the epoch
  bool applied = false;
  bool clock_reseeded = false;
  std::string note;
  std::array<gnss::MeasurementCounts, 3> counts;  // by gnss::MeasurementType
  int satellites = 0;
  bool alignment_refined = false;  // E_T_G re-solved at this epoch
  // Processing time: the refinement's GNSS-only filter (and LS when due), and the rest
  // (screening SPP, rows, gate, iterated update).
  double refine_ms = 0.0;
  double update_ms = 0.0;
  Eigen::Vector3d antenna_enu = Eigen::Vector3d::Zero();  // posterior
};

// One LIVO frame, as the bootstrap needs it.
struct LivoSample {
  Time t;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // body rate, bias removed
  // The velocity change the IMU propagation alone has integrated since the estimator started
  // (G frame; no update moves it): up to a slowly varying error, the motion without any GNSS
  // row in it, which times the GNSS after the georeference (see recalibrate_time_offset).
  Eigen::Vector3d imu_velocity_gain = Eigen::Vector3d::Zero();
  // The body rate a few milliseconds earlier, from other gyro samples than `omega` (bias
  // removed): the same rate with independent noise. The lever arm fit takes it as the
  // instrument of an instrumental-variable fit: least squares on `omega` alone, a regressor
  // partly the gyro's noise (a car's roll and pitch rates are noise alone, 3 mrad/s per sample
  // on the urban drive's IMU), draws that axis of the arm toward zero (0.5 -> 0.27 m).
  Eigen::Vector3d omega_instrument = Eigen::Vector3d::Zero();
};

class GnssFusion {
 public:
  GnssFusion(GnssFusionOptions options, Eigen::Vector3d lever_arm_guess,
             double default_mode_threshold);
  ~GnssFusion();

  // Navigation data, in any order; later records of a satellite are added to its set.
  void add_ephemeris(const rtk::KeplerEphemeris& ephemeris);
  void add_glonass_ephemeris(const rtk::GlonassEphemeris& ephemeris);
  void add_iono(const rtk::KlobucharParameters& klobuchar);
  // A complete navigation set (RINEX nav files) replacing the above.
  void set_navigation(rtk::Navigation navigation);

  bool georeferenced() const { return georeference_.has_value(); }
  const std::optional<Georeference>& georeference() const { return georeference_; }
  // Why the bootstrap has not finished yet (empty once georeferenced).
  const std::string& bootstrap_status() const { return bootstrap_status_; }

  // Record a LIVO frame (bootstrap; afterwards its speed for the time-offset refinement) /
  // a GNSS epoch (bootstrap). The epoch goes through the GNSS-only
  // filter; then an initialisation is attempted when due, with `gravity_G` the filter's
  // gravity. Returns true when this call georeferenced the run.
  void add_livo(const LivoSample& sample);
  // Every epoch first, in arrival order: the carrier-levelled ionosphere written into its
  // observations (gnss/ionosphere_leveller.hpp; nothing when levelled_ionosphere is off).
  void level_ionosphere(GnssEpoch& epoch);
  bool add_bootstrap_epoch(const GnssEpoch& epoch, const Eigen::Vector3d& gravity_G);
  // The Doppler velocity (ENU, m/s) of the bootstrap epoch tagged t_gnss, when that epoch had
  // a solution with one (the estimator's start check, lidar::start_velocity_from_gnss).
  std::optional<Eigen::Vector3d> bootstrap_velocity_enu(Time t_gnss) const;
  // The odometry restarted at another velocity: the frames recorded so far would pair the
  // GNSS speeds with a motion that was not the rig's.
  void forget_livo_history() {
    livo_.clear();
    livo_restarted_ = true;
  }
  // Straight-line fits over the LIVO frames recorded since the last forget_livo_history()
  // and the bootstrap's Doppler velocities in the same span (the clocks' offset, a tenth of a
  // second, does not move a slope): what the IMU propagation made of the motion against what
  // GNSS saw. Their difference is the gravity's error when the start's gravity came from an
  // accelerating window (the estimator's moving start by GNSS). Empty with fewer than
  // `min_samples` of either.
  struct BootstrapRates {
    Eigen::Vector3d gnss_acceleration_enu = Eigen::Vector3d::Zero();
    Eigen::Vector3d gnss_velocity_enu = Eigen::Vector3d::Zero();  // the fit at the newest epoch
    Eigen::Vector3d imu_gain_rate_G = Eigen::Vector3d::Zero();  // LivoSample::imu_velocity_gain's
    double span_s = 0.0;
    int gnss_samples = 0;
  };
  std::optional<BootstrapRates> bootstrap_rates(int min_samples = 5) const;

  // Right after the georeference: the state conditioned on the bootstrap's newest GNSS-only
  // position (see condition_on_fix).
  void anchor_to_newest_fix(esikf::State& x, esikf::Covariance& P);
  // Whether the map offset is a state after the georeference (a walk rate is set).
  bool estimates_map_offset() const {
    return options_.map_offset_walk_horizontal_m > 0.0 || options_.map_offset_walk_vertical_m > 0.0;
  }
  const GnssFusionOptions& options() const { return options_; }
  // The TDCP anchor as a consider block whose cross-covariance with the state the caller's
  // propagation and updates must carry on (see esikf::ConsiderBlock); null while there is no
  // anchor or it is held exact.
  esikf::ConsiderBlock* tdcp_anchor_block() { return anchor_uncertain() ? &anchor_block_ : nullptr; }

  // The LIVO time of a GNSS epoch (after the georeference).
  Time livo_time(const GnssEpoch& epoch) const;
  // t_gnss - t_livo in use (0 before the georeference).
  double time_offset_s() const { return georeference_ ? georeference_->time_offset_s : 0.0; }

  // After the georeference: one epoch's update of x, P at its LIVO time. `gyro` is the
  // measured body rate there, `lambda_min` the smoothed degeneracy measure.
  GnssEpochReport update(const GnssEpoch& epoch, const Eigen::Vector3d& gyro, double lambda_min,
                         esikf::State& x, esikf::Covariance& P,
                         const esikf::IteratedUpdateOptions& update_options);

  // Pose of the IMU in ENU from a G pose (after the georeference).
  Eigen::Vector3d to_enu(const Eigen::Vector3d& G_p) const;
  Eigen::Matrix3d to_enu_rotation(const Eigen::Matrix3d& G_R) const;

  // Counts of what the bootstrap and the updates did.
  int bootstrap_epochs() const { return bootstrap_epochs_; }
  int init_attempts() const { return init_attempts_; }
  int refinements() const { return refinements_; }
  // Every re-calibration of the time offset after the georeference: the window's estimate and
  // the offset in use after it (for stats.json; a user checks there how well it held).
  struct TimeOffsetRefinement {
    Time t;  // LIVO time of the epoch that triggered it
    TimeOffsetEstimate estimate;
    double offset_in_use_s = 0.0;
  };
  const std::vector<TimeOffsetRefinement>& time_offset_refinements() const {
    return time_offset_refinements_;
  }

 private:
  struct BootstrapEpoch {
    Time t_gnss;
    Eigen::Vector3d antenna_enu;
    Eigen::Matrix3d covariance;
    double speed_mps;
    Eigen::Vector3d velocity_enu;  // the Doppler velocity (when has_speed)
    bool has_speed;
  };
  struct AnchorSatellite {
    GnssObservation observation;
    gnss::SatelliteAtTransmission satellite;
  };

  const rtk::Navigation& navigation();
  bool try_initialize(const Eigen::Vector3d& gravity_G, Time now_gnss);
  // Feeds the GNSS-only filter and re-solves the alignment when due (after the georeference).
  bool refine(const GnssEpoch& epoch, const esikf::State& prior);
  // The rig's guess, or the velocity fit's estimate (LeverArmCalibrationOptions::apply).
  Eigen::Vector3d lever_arm_in_use() const;
  std::optional<LivoSample> livo_at(Time t) const;
  void initialize_clocks(const gnss::SppSolution& spp, esikf::State& x, esikf::Covariance& P);
  bool anchor_uncertain() const {
    return last_update_ && options_.tdcp_anchor_uncertainty && anchor_block_.size() > 0;
  }
  // A state column restarted without correlation (fresh clocks): none with the anchor either.
  void decorrelate_anchor(int column);
  // Steps of update(): the rows at the prior, the clock re-seeding on a common pseudorange
  // innovation (true when a clock moved), and the dual-mode gate (counts into the report).
  std::vector<RowLinearization> linearize_rows(const std::vector<GnssRow>& rows,
                                               const esikf::State& x,
                                               const AntennaGeometry& geometry) const;
  bool reseed_clocks(const std::vector<GnssRow>& rows, const std::vector<RowLinearization>& prior,
                     esikf::State& x, esikf::Covariance& P, GnssEpochReport& report) const;
  std::vector<GnssRow> gate_rows(const std::vector<GnssRow>& rows,
                                 const std::vector<RowLinearization>& prior,
                                 const esikf::Covariance& P, FusionMode mode,
                                 GnssEpochReport& report);

  GnssFusionOptions options_;
  Eigen::Vector3d lever_arm_guess_;
  double mode_threshold_;

  // Navigation data: records as received, the RTKLIB set rebuilt when they change.
  std::vector<rtk::KeplerEphemeris> kepler_;
  std::vector<rtk::GlonassEphemeris> glonass_;
  rtk::KlobucharParameters klobuchar_{};
  bool navigation_dirty_ = true;
  bool navigation_fixed_ = false;  // set_navigation was called
  std::unique_ptr<rtk::Navigation> navigation_;

  gnss::IonosphereLeveller ionosphere_leveller_;

  // Bootstrap.
  std::unique_ptr<gnss::GnssFilter> bootstrap_filter_;
  std::optional<geo::EnuFrame> enu_;
  std::deque<BootstrapEpoch> bootstrap_;
  std::deque<LivoSample> livo_;
  bool livo_restarted_ = false;  // forget_livo_history() was called
  std::optional<Time> last_attempt_;
  std::string bootstrap_status_ = "waiting for GNSS epochs";
  int bootstrap_epochs_ = 0;
  int init_attempts_ = 0;
  std::optional<Georeference> georeference_;
  std::vector<AlignmentSample> refine_samples_;
  std::optional<AlignmentSample> pending_sample_;
  struct TimedVelocity {
    Time t;
    Eigen::Vector3d velocity;  // LIVO: the antenna's in G; GNSS: Doppler velocity in ENU
    Eigen::Vector3d imu_only = Eigen::Vector3d::Zero();  // LIVO: from imu_velocity_gain, in G
    Eigen::Vector3d imu_gain = Eigen::Vector3d::Zero();  // LIVO: imu_velocity_gain itself
    Eigen::Matrix3d rate_matrix = Eigen::Matrix3d::Zero();  // LIVO: G_R_I hat(omega)
    Eigen::Matrix3d instrument_matrix = Eigen::Matrix3d::Zero();  // G_R_I hat(omega_instrument)
  };
  std::deque<TimedVelocity> livo_velocities_, gnss_velocities_;  // after the georeference
  void recalibrate_time_offset(Time now);
  // Adds the velocities since the last call to the lever arm's fit (a margin of its high-pass
  // window short of the newest) and re-estimates it.
  void calibrate_lever_arm();
  bool keeps_velocities() const {
    return options_.refine_time_offset || options_.lever_arm_calibration.enable;
  }
  LeverArmCalibration lever_arm_calibration_;
  // spp.second_signals, parsed: the iono-free Doppler's second signal, by preference.
  std::vector<gnss::SignalId> second_signals_;
  std::optional<Time> lever_arm_added_until_;  // LIVO time
  std::vector<TimeOffsetRefinement> time_offset_refinements_;
  std::optional<Time> last_refine_sample_, last_refine_;
  std::optional<Time> first_speed_calibration_;  // bootstrap: the first speed DTW that held
  int refinements_ = 0;
  gnss::LocalToEcef G_to_ecef_;

  // Updates.
  gnss::CycleSlipDetector slips_;
  std::optional<Time> last_update_;    // LIVO time of the previous epoch's update
  // The GNSS time offset that placed the anchor's state: an anchor taken at another offset is
  // a state at another instant than its epoch (20 m/s times a 1 ms change is 2 cm of TDCP).
  double anchor_time_offset_s_ = 0.0;
  std::optional<Time> last_code_update_;
  gnss::TdcpAnchor anchor_;
  Eigen::Vector3d anchor_antenna_G_ = Eigen::Vector3d::Zero();  // anchor_'s antenna in G
  esikf::ConsiderBlock anchor_block_;  // its uncertainty (tdcp_anchor_uncertainty)
  std::map<SatelliteId, AnchorSatellite> anchor_satellites_;
  std::array<bool, kNumClockSystems> clock_initialized_{};
  int rejecting_epochs_ = 0;
};

}  // namespace livgo::fusion
