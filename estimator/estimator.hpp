#pragma once
// The estimator facade: sensor data in (core types, any order within a small window), one
// FrameResult per LiDAR frame out. No I/O: what happened (skipped frames, gaps, resets) is in
// the results and in take_events(), for the pipeline to log and report.
//
//   Estimator est(options);
//   for (msg : stream) { est.feed_imu(...) / est.feed_lidar(...); while (est.pop_result(r)) ...; }
//   est.finish(); while (est.pop_result(r)) ...;
#include <Eigen/Core>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/imu.hpp"
#include "core/lidar.hpp"
#include "core/rig.hpp"
#include "estimator/esikf/imu_initializer.hpp"
#include "estimator/esikf/imu_propagation.hpp"
#include "estimator/esikf/iterated_update.hpp"
#include "estimator/esikf/rts_smoother.hpp"
#include "estimator/fusion/gnss_fusion.hpp"
#include "estimator/lidar/degeneracy.hpp"
#include "estimator/lidar/point_to_plane.hpp"
#include "estimator/lidar/preprocess.hpp"
#include "estimator/lidar/start_motion.hpp"
#include "estimator/lidar/undistortion.hpp"
#include "estimator/lidar/voxel_map.hpp"

namespace livgo {

// YAML section `estimator`: limits on the input.
struct EstimatorLimits {
  double max_imu_gap_s = 0.5;     // a longer gap: constant-velocity bridge, widened priors
  double max_scan_duration_s = 0.5;  // longer sweeps are rejected as corrupt
  int min_points = 20;            // fewer usable points: the frame is skipped
  int min_matches = 10;           // fewer plane matches: no LiDAR update (IMU only)
  double sliding_map_every_s = 1.0;  // how often far voxels are dropped
  double gap_speed_change_mps = 1.0;  // across an IMU gap: how much the speed may change
  double gap_turn_rate_radps = 0.2;   // and the heading, per second of gap
  void bind(ConfigSection& s);
};

// YAML section `visual`: the switch of the visual photometric update a later issue adds. It
// exists now so configurations stay valid; `enable: true` is reported, not silently ignored.
struct VisualOptions {
  bool enable = false;
  void bind(ConfigSection& s);
};

// YAML section `lio_map_offset`. GNSS off: the map laid along the position directions the
// LiDAR update drops (below the floor it used: lidar_update.min_information, or the raised
// floor of lidar_update.weak_floor_hysteresis) follows the pose. The map offset
// (NavState::map_offset) becomes a state that takes the pose's error along those directions,
// so that the LiDAR after a corridor measures the pose against the map the corridor laid,
// not against G, and the pose in G stays the IMU's dead reckoning. When the LiDAR holds the
// motion again, the velocity it sees corrects that dead reckoning: in the filter through the
// correlation the dead reckoning built between velocity and position, and, with
// smoother.enable (which then records the LIO run from the initialisation), over the whole
// stretch. Off by default; config/presets/handheld.yaml turns it on.
//
// Only in long weak stretches: the offset is one vector for the whole map, so a map laid at a
// drifted pose and the older map seen again after a short stretch (a turn under trees, a
// walk past a single facade) would disagree through it. The older map then holds the pose,
// as without this option. A corridor or a tunnel leaves it behind. The stretch is timed from
// when the smoothed position information (lidar::Degeneracy) fell below
// lidar_update.min_information; the frames before min_weak_s lay their map as absolute,
// which along the weak directions constrains nothing later, so the tie at min_weak_s still
// hands the offset the whole stretch's drift.
struct LioMapOffsetOptions {
  bool enable = false;
  double min_weak_s = 15.0;
  void bind(ConfigSection& s);
};

struct EstimatorOptions {
  esikf::PropagationOptions propagation;
  esikf::IteratedUpdateOptions update;
  esikf::ImuInitOptions imu_init;
  lidar::PreprocessOptions lidar;
  lidar::PointToPlaneOptions lidar_update;
  lidar::VoxelMapOptions voxel_map;
  lidar::DegeneracyOptions degeneracy;
  lidar::StartMotionOptions start_motion;
  EstimatorLimits limits;
  fusion::GnssFusionOptions gnss;
  VisualOptions visual;
  esikf::RtsSmootherOptions smoother;
  LioMapOffsetOptions lio_map_offset;
  RigOptions rig;

  // Visits (section name, options) for every section the estimator reads, `rig` included.
  template <class Visitor>
  void for_each_section(Visitor&& visit) {
    visit("rig", rig);
    visit("propagation", propagation);
    visit("update", update);
    visit("imu_init", imu_init);
    visit("lidar", lidar);
    visit("lidar_update", lidar_update);
    visit("voxel_map", voxel_map);
    visit("degeneracy", degeneracy);
    visit("start_motion", start_motion);
    visit("estimator", limits);
    visit("gnss", gnss);
    visit("visual", visual);
    visit("smoother", smoother);
    visit("lio_map_offset", lio_map_offset);
  }
};

enum class FrameStatus {
  ok,            // LiDAR update applied
  imu_only,      // propagated, no usable LiDAR update (too few matches); map not extended
  first_frame,   // the first frame after initialisation: it starts the map
  skipped,       // not used; reason says why
};
const char* to_string(FrameStatus status);

struct FrameTimings {
  double preprocess_ms = 0.0;
  double propagate_ms = 0.0;
  double undistort_ms = 0.0;
  double update_ms = 0.0;
  double map_ms = 0.0;
  double total_ms = 0.0;  // everything above
};

struct FrameResult {
  Time t;  // scan end
  FrameStatus status = FrameStatus::skipped;
  std::string reason;  // for skipped / imu_only frames
  esikf::State state;
  esikf::Covariance covariance = esikf::Covariance::Zero();
  // Every valid return of the scan (before downsampling), undistorted, in G.
  std::vector<Eigen::Vector3f> points_world;
  std::vector<float> intensities;
  lidar::DegeneracyMeasure degeneracy;
  size_t points_raw = 0, points_used = 0, points_matched = 0;
  int iterations = 0;
  FrameTimings timings;
};

class Estimator {
 public:
  explicit Estimator(EstimatorOptions options);
  ~Estimator();

  void feed_imu(const ImuSample& sample);
  void feed_lidar(LidarScan scan);
  // GNSS (used when options.gnss.enable): observation epochs in receiver time, and the
  // navigation data they need, either as broadcast records or as a complete set.
  void feed_gnss(GnssEpoch epoch);  // by value: the levelled ionosphere is written into it
  void feed_ephemeris(const rtk::KeplerEphemeris& ephemeris);
  void feed_glonass_ephemeris(const rtk::GlonassEphemeris& ephemeris);
  void feed_iono(const rtk::KlobucharParameters& klobuchar);
  void set_navigation(rtk::Navigation navigation);
  // End of input: frames still waiting for IMU are reported as skipped.
  void finish();

  bool pop_result(FrameResult& out);
  // One report per GNSS epoch used after the georeference.
  bool pop_gnss_report(fusion::GnssEpochReport& out);
  // nullptr when GNSS is off.
  const fusion::GnssFusion* gnss() const { return gnss_.get(); }
  // Notable events since the last call (IMU gaps, time jumps, re-initialisations).
  std::vector<std::string> take_events();

  bool initialized() const { return initialized_; }
  const esikf::State& state() const { return state_; }
  const lidar::VoxelMap& map() const { return *map_; }
  // Counts of dropped inputs by reason.
  const std::map<std::string, size_t>& drops() const { return drops_; }
  // The LiDAR frames since the georeference, smoothed over the whole run (options.smoother;
  // call after finish()). Empty when off or never georeferenced.
  std::vector<esikf::State> smoothed_frames() const;

 private:
  void process_ready();
  void process_gnss(const GnssEpoch& epoch);
  void process_scan(const LidarScan& scan);
  // Propagates to t over the buffered IMU samples, recording the motion for undistortion.
  void propagate_to(Time t, std::vector<lidar::MotionSample>* motion);
  // The GNSS's TDCP anchor, whose correlation with the state every propagation and update
  // carries on (null without one).
  esikf::ConsiderBlock* tdcp_anchor() { return gnss_ ? gnss_->tdcp_anchor_block() : nullptr; }
  // What a failed step rolls back: state, covariance and the anchor's correlation.
  struct Snapshot {
    esikf::State state;
    esikf::Covariance covariance;
    esikf::ConsiderBlock anchor;
  };
  Snapshot snapshot();
  void restore(const Snapshot& s);
  void drop(const std::string& reason);
  void emit_skipped(const LidarScan& scan, const std::string& reason);
  void relocalise(const std::string& reason, double gap_s);

  EstimatorOptions options_;
  esikf::ProcessNoise noise_;
  Eigen::Isometry3d imu_T_lidar_;
  esikf::ImuInitializer initializer_;
  std::unique_ptr<lidar::VoxelMap> map_;
  lidar::DegeneracyMonitor degeneracy_;

  bool initialized_ = false;

  bool input_finished_ = false;  // finish() was called
  bool map_started_ = false;
  // The first frame's points (IMU frame) and state, until the second frame has checked whether
  // the start moved (lidar/start_motion.hpp).
  struct FirstScan {
    std::vector<Eigen::Vector3d> body;
    esikf::State state;
  };
  std::optional<FirstScan> first_scan_;
  bool start_checked_ = false;
  // The second frame: whether the first two scans moved; when they did, the velocity is set
  // from them and the map restarts (returns true: the frame lays no map).
  bool check_start_motion(const std::vector<Eigen::Vector3d>& body, FrameResult& r);
  // The scans could not tell whether the start moved: the first GNSS velocity decides
  // (StartMotionOptions::gnss_speed), until gnss_wait_s after start_checked_at_.
  bool start_speed_unknown_ = false;
  Time start_checked_at_;
  void check_gnss_start_speed(const GnssEpoch& epoch);
  // After such a start, gnss_tilt_fit_s later: the gravity's tilt from the velocity change
  // GNSS saw against the IMU's (StartMotionOptions::gnss_tilt_fit_s).
  bool start_tilt_due_ = false;
  Time start_restarted_at_;
  Eigen::Matrix3d start_G_R_enu_ = Eigen::Matrix3d::Identity();
  void check_gnss_start_tilt();
  // A moving start: this velocity and its covariance (cross terms cleared), and the map
  // restarts with the next frame (the scans so far were undistorted at the old velocity).
  void restart_at_velocity(const Eigen::Vector3d& velocity, const Eigen::Matrix3d& covariance);
  // NavState::map_offset is a state: after the georeference, when a walk rate is set; in a
  // LIO run (GNSS off) with lio_map_offset.
  bool map_offset_estimated() const {
    if (!gnss_) return options_.lio_map_offset.enable;
    return gnss_->georeferenced() && gnss_->estimates_map_offset();
  }
  void set_map_offset_walk();  // the offset's process noise for the scene the LiDAR sees
  // The projector onto the directions where the frame's LiDAR information is below `limit`
  // (GnssFusionOptions::map_offset_follow_information after the georeference, the update's
  // floor in a LIO run): the map offset takes the position's error along them.
  Eigen::Matrix3d weak_map_directions(const esikf::Covariance& information, double limit) const;
  // LIO: whether the weak stretch this frame is in has lasted lio_map_offset.min_weak_s
  // (always true with GNSS on); tracks the stretch's start.
  bool lio_weak_stretch_long_enough(Time t, double smoothed_position_information);
  std::optional<Time> weak_stretch_start_;  // the weak stretch's first frame (LIO), if in one
  // Ties the map offset to the position along `weak` (a projector; zero: nothing), in the
  // filter and, as a transition, in the smoother's record.
  void tie_map_offset(const Eigen::Matrix3d& weak);
  esikf::State state_;
  esikf::Covariance covariance_ = esikf::Covariance::Identity();
  // Active between the georeference (LIO with lio_map_offset: the initialisation) and a
  // re-localisation.
  esikf::RtsRecorder smoother_;
  ImuSample last_imu_;  // the IMU sample at state_.t (interpolated at scan ends)
  bool have_last_imu_ = false;
  // Sum of the velocity changes the IMU propagation applied (no update moves it): the GNSS
  // time refinement's motion without GNSS in it (fusion::LivoSample::imu_velocity_gain).
  Eigen::Vector3d imu_velocity_gain_ = Eigen::Vector3d::Zero();
  // The gyro of the two IMU samples before last_imu_, newest first: a rate whose noise is
  // independent of last_imu_'s (fusion::LivoSample::omega_instrument).
  Eigen::Vector3d gyro_before_ = Eigen::Vector3d::Zero(), gyro_two_before_ = Eigen::Vector3d::Zero();
  Time newest_imu_t_;
  bool have_imu_ = false;
  Time last_scan_end_;
  bool have_scan_ = false;
  Time last_sliding_;

  std::deque<ImuSample> imu_buffer_;  // samples after state_.t
  uint64_t scans_processed_ = 0;      // seeds the downsample grid's offset
  // Scans waiting for IMU to cover their end, which is kept: LidarScan::end() walks every
  // point, and the wait is checked on every IMU sample.
  struct PendingScan {
    LidarScan scan;
    Time end;
  };
  std::deque<PendingScan> scans_;
  // Motion since the last scan end, for the next scan's undistortion; GNSS updates in
  // between move it with the state.
  std::vector<lidar::MotionSample> motion_;
  std::unique_ptr<fusion::GnssFusion> gnss_;
  std::deque<GnssEpoch> gnss_epochs_;  // after the georeference, waiting for IMU
  std::deque<fusion::GnssEpochReport> gnss_reports_;
  lidar::DegeneracyMeasure last_degeneracy_;
  lidar::WeakFloorState weak_floor_;  // lidar_update.weak_floor_hysteresis's state
  lidar::AccelBiasHold accel_bias_hold_;  // lidar_update.hold_accel_bias_until_turn_deg's
  std::deque<FrameResult> results_;
  std::vector<std::string> events_;
  std::map<std::string, size_t> drops_;
};

}  // namespace livgo
