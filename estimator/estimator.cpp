#include "estimator/estimator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/lie.hpp"
#include "estimator/lidar/undistortion.hpp"

namespace livgo {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

ImuSample interpolate(const ImuSample& a, const ImuSample& b, Time t) {
  const double span = diff_seconds(b.t, a.t);
  const double w = span > 0.0 ? diff_seconds(t, a.t) / span : 0.0;
  ImuSample s;
  s.t = t;
  s.gyro = (1.0 - w) * a.gyro + w * b.gyro;
  s.accel = (1.0 - w) * a.accel + w * b.accel;
  return s;
}

std::string format_seconds(double s) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed << s << " s";
  return o.str();
}

}  // namespace

void EstimatorLimits::bind(ConfigSection& s) {
  s.field("max_imu_gap_s", max_imu_gap_s, "longer IMU gaps re-localise the filter");
  s.field("max_scan_duration_s", max_scan_duration_s, "longer sweeps are rejected");
  s.field("min_points", min_points, "frames with fewer usable points are skipped");
  s.field("min_matches", min_matches, "fewer plane matches: no LiDAR update");
  s.field("sliding_map_every_s", sliding_map_every_s, "how often far voxels are dropped");
  s.field("gap_speed_change_mps", gap_speed_change_mps,
          "speed change allowed across an IMU gap (widens the priors)");
  s.field("gap_turn_rate_radps", gap_turn_rate_radps,
          "turn rate allowed across an IMU gap (widens the attitude prior)");
}

void LioMapOffsetOptions::bind(ConfigSection& s) {
  s.field("enable", enable,
          "GNSS off: in a long weak stretch the map laid along the directions the LiDAR drops "
          "follows the pose (a map-offset state), so the velocity seen after it corrects the "
          "stretch's drift; with smoother.enable the LIO run is smoothed too");
  s.field("min_weak_s", min_weak_s,
          "the map follows the pose once the smoothed position information has been below "
          "lidar_update.min_information this long (shorter stretches: the map seen again "
          "after them holds the pose)");
}

void VisualOptions::bind(ConfigSection& s) {
  s.field("enable", enable, "visual photometric update (not in this build yet)");
}

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::ok:
      return "ok";
    case FrameStatus::imu_only:
      return "imu_only";
    case FrameStatus::first_frame:
      return "first_frame";
    case FrameStatus::skipped:
      return "skipped";
  }
  return "?";
}

Estimator::Estimator(EstimatorOptions options)
    : options_(std::move(options)),
      noise_(esikf::make_process_noise(options_.propagation, options_.rig.imu.gyro_noise,
                                       options_.rig.imu.accel_noise,
                                       options_.rig.imu.gyro_bias_walk,
                                       options_.rig.imu.accel_bias_walk)),
      imu_T_lidar_(options_.rig.lidar.imu_T_lidar),
      initializer_(options_.imu_init,
                   esikf::ImuWhiteNoise{options_.rig.imu.gyro_noise, options_.rig.imu.accel_noise}),
      map_(std::make_unique<lidar::VoxelMap>(options_.voxel_map)),
      degeneracy_(options_.degeneracy) {
  lidar::validate(options_.lidar_update);
  if (!(std::isfinite(options_.lio_map_offset.min_weak_s) && options_.lio_map_offset.min_weak_s >= 0.0)) {
    throw Error("lio_map_offset.min_weak_s must be a finite number of seconds >= 0");
  }
  if (options_.gnss.enable) {
    gnss_ = std::make_unique<fusion::GnssFusion>(options_.gnss, options_.rig.gnss.lever_arm_guess,
                                                 options_.degeneracy.threshold);
  }
  imu_T_lidar_.linear() = normalize_rotation(imu_T_lidar_.linear());
  options_.lidar.blind_m = options_.rig.lidar.blind_m;
}

Estimator::~Estimator() = default;

void Estimator::drop(const std::string& reason) { ++drops_[reason]; }

bool Estimator::pop_gnss_report(fusion::GnssEpochReport& out) {
  if (gnss_reports_.empty()) return false;
  out = std::move(gnss_reports_.front());
  gnss_reports_.pop_front();
  return true;
}

void Estimator::feed_ephemeris(const rtk::KeplerEphemeris& e) {
  if (gnss_) gnss_->add_ephemeris(e);
}
void Estimator::feed_glonass_ephemeris(const rtk::GlonassEphemeris& e) {
  if (gnss_) gnss_->add_glonass_ephemeris(e);
}
void Estimator::feed_iono(const rtk::KlobucharParameters& k) {
  if (gnss_) gnss_->add_iono(k);
}
void Estimator::set_navigation(rtk::Navigation navigation) {
  if (gnss_) gnss_->set_navigation(std::move(navigation));
}

void Estimator::feed_gnss(GnssEpoch epoch) {
  if (!gnss_) return;
  if (!initialized_) {
    drop("gnss: before IMU initialisation");
    return;
  }
  gnss_->level_ionosphere(epoch);
  if (!gnss_->georeferenced()) {
    // Bootstrap: the epoch only needs the LIVO history, not the filter at its time.
    const bool georeferenced = gnss_->add_bootstrap_epoch(epoch, state_.gravity);
    if (!georeferenced && start_speed_unknown_) {
      check_gnss_start_speed(epoch);
    } else if (!georeferenced && start_tilt_due_) {
      check_gnss_start_tilt();
    }
    if (georeferenced) {
      const fusion::Georeference& g = *gnss_->georeference();
      std::ostringstream o;
      o.precision(4);
      o << "georeferenced at " << g.initialized_at.to_iso_gpst() << ": GNSS time offset "
        << g.time_offset_s << " s, yaw " << g.alignment.yaw_rad * 57.29577951308232
        << " deg, lever arm [" << g.alignment.lever_arm.transpose() << "] m, residual rms "
        << g.alignment.rms_m << " m over " << g.alignment.samples << " epochs";
      events_.push_back(o.str());
      gnss_->anchor_to_newest_fix(state_, covariance_);
      // From now on the map may drift from G (see GnssFusionOptions::map_offset_walk_*).
      if (map_offset_estimated()) set_map_offset_walk();
      if (options_.smoother.enable) smoother_.begin(state_, covariance_);
    }
    return;
  }
  if (gnss_->livo_time(epoch) < state_.t) {
    drop("gnss: epoch arrived after its time was processed (raise gnss.max_latency_s)");
    return;
  }
  if (!gnss_epochs_.empty() && !(gnss_epochs_.back().t < epoch.t)) {
    drop("gnss: epoch not after the previous one");
    return;
  }
  gnss_epochs_.push_back(std::move(epoch));
  process_ready();
}

bool Estimator::pop_result(FrameResult& out) {
  if (results_.empty()) return false;
  out = std::move(results_.front());
  results_.pop_front();
  return true;
}

std::vector<std::string> Estimator::take_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

void Estimator::feed_imu(const ImuSample& sample) {
  if (!sample.gyro.allFinite() || !sample.accel.allFinite()) {
    drop("imu: non-finite sample");
    return;
  }
  if (have_imu_ && !(newest_imu_t_ < sample.t)) {
    drop(sample.t == newest_imu_t_ ? "imu: duplicate stamp" : "imu: stamp went backwards");
    return;
  }
  if (have_imu_) {
    const double gap = diff_seconds(sample.t, newest_imu_t_);
    if (gap > options_.limits.max_imu_gap_s) {
      relocalise("IMU gap of " + format_seconds(gap) + " at " + sample.t.to_iso_gpst(), gap);
    }
  }
  newest_imu_t_ = sample.t;
  have_imu_ = true;

  if (!initialized_) {
    if (auto init = initializer_.add(sample)) {
      state_ = init->state;
      covariance_ = init->covariance;
      last_imu_ = init->sample_at_state;
      // Initialised on a static prefix: propagate through the rest of the window.
      imu_buffer_.assign(init->later_samples.begin(), init->later_samples.end());
      have_last_imu_ = true;
      initialized_ = true;
      events_.push_back("initialised at " + state_.t.to_iso_gpst() + ": " + init->summary);
      // A LIO run with the map offset is smoothed from here (a fusion run from its
      // georeference).
      if (!gnss_ && map_offset_estimated() && options_.smoother.enable) {
        smoother_.begin(state_, covariance_);
      }
    }
    // Scans that ended before the initial state cannot be used.
    while (!scans_.empty() && initialized_ && scans_.front().end <= state_.t) {
      emit_skipped(scans_.front().scan, "before IMU initialisation");
      scans_.pop_front();
    }
    return;
  }
  imu_buffer_.push_back(sample);
  process_ready();
}

void Estimator::relocalise(const std::string& reason, double gap_s) {
  // Across a gap the best guess is constant velocity: most rigs keep moving the way they were.
  // Position, velocity and attitude priors are widened by what the gap could have changed, so
  // the next LiDAR updates re-localise in the existing map. Before initialisation: start over.
  if (!initialized_) {
    initializer_.reset();
    events_.push_back(reason + ": IMU initialisation restarted");
    return;
  }
  events_.push_back(reason + ": re-localising (constant-velocity bridge, priors widened)");
  smoother_.end();  // nothing links the states across the gap
  imu_buffer_.clear();
  motion_.clear();
  have_last_imu_ = false;
  state_.p += state_.v * gap_s;
  const double speed_change = options_.limits.gap_speed_change_mps;
  const double position_sigma = 0.5 + speed_change * gap_s;
  const double yaw_sigma = std::min(1.0, options_.limits.gap_turn_rate_radps * gap_s);
  covariance_.block<3, 3>(esikf::idx::pos, esikf::idx::pos) +=
      Eigen::Matrix3d::Identity() * position_sigma * position_sigma;
  covariance_.block<3, 3>(esikf::idx::vel, esikf::idx::vel) +=
      Eigen::Matrix3d::Identity() * speed_change * speed_change;
  covariance_.block<3, 3>(esikf::idx::rot, esikf::idx::rot) +=
      Eigen::Matrix3d::Identity() * yaw_sigma * yaw_sigma;
  // Scans inside the gap have no IMU to undistort them.
  while (!scans_.empty()) {
    emit_skipped(scans_.front().scan, "inside an IMU gap");
    scans_.pop_front();
  }
}

void Estimator::feed_lidar(LidarScan scan) {
  const Time end = scan.end();
  const double duration = diff_seconds(end, scan.start);
  if (!(duration >= 0.0) || duration > options_.limits.max_scan_duration_s) {
    emit_skipped(scan, "sweep of " + format_seconds(duration) + " (point times corrupt)");
    return;
  }
  if (have_scan_ && !(last_scan_end_ < end)) {
    emit_skipped(scan, "scan end not after the previous scan's (time went backwards)");
    return;
  }
  last_scan_end_ = end;
  have_scan_ = true;
  scans_.push_back(PendingScan{std::move(scan), end});
  if (initialized_) process_ready();
}

void Estimator::finish() {
  // No more input: nothing can arrive late any more, so what the IMU covers is processed now.
  input_finished_ = true;
  process_ready();
  while (!scans_.empty()) {
    emit_skipped(scans_.front().scan, "end of input before IMU covered the sweep");
    scans_.pop_front();
  }
}

void Estimator::emit_skipped(const LidarScan& scan, const std::string& reason) {
  FrameResult r;
  r.t = scan.end();
  r.status = FrameStatus::skipped;
  r.reason = reason;
  r.state = state_;
  r.covariance = covariance_;
  r.points_raw = scan.points.size();
  drop("lidar: " + reason);
  results_.push_back(std::move(r));
}

void Estimator::process_ready() {
  // Scans and GNSS epochs in time order, each once the IMU covers it; scans wait a little
  // longer when GNSS is on, for epochs that arrive late. An epoch stamped in GPS time reaches
  // the input when the LIVO clock has run on by the time offset, so a positive offset adds to
  // the wait (with 0.56 s and a plain 0.2 s wait every epoch after the georeference was late).
  double scan_wait = 0.0;
  if (gnss_ && !input_finished_) {
    scan_wait = options_.gnss.max_latency_s + std::max(0.0, gnss_->time_offset_s());
  }
  while (initialized_ && have_imu_) {
    const bool have_scan = !scans_.empty();
    const bool have_gnss = !gnss_epochs_.empty();
    if (have_gnss) {
      const Time t = gnss_->livo_time(gnss_epochs_.front());
      if ((!have_scan || t <= scans_.front().end) && newest_imu_t_ >= t) {
        const GnssEpoch epoch = std::move(gnss_epochs_.front());
        gnss_epochs_.pop_front();
        if (t < state_.t) {
          drop("gnss: epoch before the filter's current time");
        } else {
          process_gnss(epoch);
        }
        continue;
      }
    }
    if (!have_scan || diff_seconds(newest_imu_t_, scans_.front().end) < scan_wait) break;
    if (have_gnss && gnss_->livo_time(gnss_epochs_.front()) <= scans_.front().end) break;
    const LidarScan scan = std::move(scans_.front().scan);
    scans_.pop_front();
    if (scan.end() <= state_.t) {
      emit_skipped(scan, "ends before the filter's current time");
      continue;
    }
    process_scan(scan);
  }
}

void Estimator::process_gnss(const GnssEpoch& epoch) {
  propagate_to(gnss_->livo_time(epoch), &motion_);
  if (!esikf::is_valid(state_) || !covariance_.allFinite()) {
    drop("gnss: propagation to the epoch failed");  // the next scan re-localises
    smoother_.end();
    return;
  }
  const esikf::State predicted = state_;
  const esikf::Covariance predicted_cov = covariance_;
  fusion::GnssEpochReport report = gnss_->update(
      epoch, last_imu_.gyro, last_degeneracy_.smoothed_position, state_, covariance_,
      options_.update);
  smoother_.add(predicted, predicted_cov, state_, covariance_, false);
  // The motion recorded since the last scan end moves with the correction, so the next
  // scan's undistortion sees one continuous trajectory.
  const Eigen::Matrix3d dR = state_.R * predicted.R.transpose();
  for (auto& m : motion_) {
    m.p = dR * (m.p - predicted.p) + state_.p;
    m.R = dR * m.R;
    m.v = dR * m.v + (state_.v - dR * predicted.v);
  }
  gnss_reports_.push_back(std::move(report));
}

void Estimator::set_map_offset_walk() {
  // The map drifts from ENU while it is built from poses the LiDAR cannot hold (degenerate
  // scans: the pose dead-reckons, and so does the map it lays down); a structured scene
  // re-observes the map it has and keeps it where it is.
  if (!gnss_) return;  // LIO: the map follows the pose only where the LiDAR cannot hold it
  const fusion::GnssFusionOptions& o = gnss_->options();
  const double scale = last_degeneracy_.degenerate ? 1.0 : o.map_offset_walk_structured_scale;
  noise_.map_offset_walk_horizontal = scale * o.map_offset_walk_horizontal_m;
  noise_.map_offset_walk_vertical = scale * o.map_offset_walk_vertical_m;
}

bool Estimator::lio_weak_stretch_long_enough(Time t, double smoothed_position_information) {
  if (gnss_) return true;  // the fusion ties every weak frame (its GNSS holds the offset)
  if (smoothed_position_information >= options_.lidar_update.min_information) {
    weak_stretch_start_.reset();
    return false;
  }
  if (!weak_stretch_start_) weak_stretch_start_ = t;
  return diff_seconds(t, *weak_stretch_start_) >= options_.lio_map_offset.min_weak_s;
}

Eigen::Matrix3d Estimator::weak_map_directions(const esikf::Covariance& information,
                                               double limit) const {
  if (!(limit > 0.0)) return Eigen::Matrix3d::Zero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(
      information.block<3, 3>(esikf::idx::pos, esikf::idx::pos));
  Eigen::Matrix3d weak = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (eig.eigenvalues()[i] < limit) {
      const Eigen::Vector3d u = eig.eigenvectors().col(i);
      weak += u * u.transpose();
    }
  }
  return weak;
}

void Estimator::tie_map_offset(const Eigen::Matrix3d& weak) {
  if (weak.isZero()) return;
  esikf::ConsiderBlock* anchor = tdcp_anchor();
  esikf::tie_map_offset_to_position(covariance_, weak, anchor ? &anchor->cross : nullptr);
  smoother_.apply_transition(esikf::map_offset_tie_transition(weak));
}

std::vector<esikf::State> Estimator::smoothed_frames() const {
  std::vector<esikf::State> out;
  for (const auto& n : smoother_.smooth()) {
    if (n.frame) out.push_back(n.state);
  }
  return out;
}

Estimator::Snapshot Estimator::snapshot() {
  const esikf::ConsiderBlock* anchor = tdcp_anchor();
  return {state_, covariance_, anchor ? *anchor : esikf::ConsiderBlock{}};
}

void Estimator::restore(const Snapshot& s) {
  state_ = s.state;
  covariance_ = s.covariance;
  esikf::ConsiderBlock* anchor = tdcp_anchor();
  if (anchor && s.anchor.size() == anchor->size()) *anchor = s.anchor;
}

void Estimator::propagate_to(Time t, std::vector<lidar::MotionSample>* motion) {
  if (!have_last_imu_) {
    // After a gap: restart propagation at the first sample after it.
    if (imu_buffer_.empty()) return;
    last_imu_ = imu_buffer_.front();
    imu_buffer_.pop_front();
    state_.t = last_imu_.t;
    have_last_imu_ = true;
  }
  auto step = [&](const ImuSample& next) {
    if (motion) {
      const double dt = diff_seconds(next.t, last_imu_.t);
      const Eigen::Vector3d gyro = 0.5 * (last_imu_.gyro + next.gyro) - state_.gyro_bias;
      const Eigen::Vector3d accel = 0.5 * (last_imu_.accel + next.accel) - state_.accel_bias;
      lidar::MotionSample m;
      m.t = state_.t;
      m.R = state_.R;
      m.p = state_.p;
      m.v = state_.v;
      m.gyro = gyro;
      m.accel_world = state_.R * so3::exp(0.5 * gyro * dt) * accel + state_.gravity;
      motion->push_back(m);
    }
    const Eigen::Vector3d v_before = state_.v;
    esikf::propagate(state_, covariance_, last_imu_, next, noise_, tdcp_anchor(),
                     smoother_.transition());
    imu_velocity_gain_ += state_.v - v_before;
    gyro_two_before_ = gyro_before_;
    gyro_before_ = last_imu_.gyro;
    last_imu_ = next;
  };
  while (!imu_buffer_.empty() && imu_buffer_.front().t <= t) {
    step(imu_buffer_.front());
    imu_buffer_.pop_front();
  }
  if (state_.t < t && !imu_buffer_.empty()) step(interpolate(last_imu_, imu_buffer_.front(), t));
}

void Estimator::process_scan(const LidarScan& scan) {
  const auto frame_start = Clock::now();
  FrameResult r;
  r.t = scan.end();
  r.points_raw = scan.points.size();

  auto t0 = Clock::now();
  const std::vector<lidar::ScanPoint> valid = lidar::valid_points(scan, options_.lidar);
  r.timings.preprocess_ms = ms_since(t0);

  t0 = Clock::now();
  std::vector<lidar::MotionSample> motion;
  motion.swap(motion_);
  const Snapshot before = snapshot();
  propagate_to(scan.end(), &motion);
  r.timings.propagate_ms = ms_since(t0);
  if (!esikf::is_valid(state_) || !covariance_.allFinite()) {
    restore(before);
    relocalise("propagation produced an invalid state at " + scan.end().to_iso_gpst(), 0.0);
    emit_skipped(scan, "propagation failed");
    return;
  }
  // The prediction: undistortion and the update's subset use its pose, the smoother all of it.
  const esikf::State predicted = state_;
  const esikf::Covariance predicted_cov = covariance_;

  // Every valid return is undistorted once (the output cloud needs them all); the update's
  // subset is then chosen on a grid shifted at random every scan (see preprocess.hpp).
  t0 = Clock::now();
  const std::vector<Eigen::Vector3d> all_body =
      lidar::undistort(valid, scan.start, motion, predicted.R, predicted.p, imu_T_lidar_);
  r.timings.undistort_ms = ms_since(t0);

  t0 = Clock::now();
  std::vector<Eigen::Vector3d> predicted_world;
  predicted_world.reserve(all_body.size());
  for (const auto& b : all_body) predicted_world.push_back(predicted.R * b + predicted.p);
  const std::vector<size_t> used = lidar::select_indices(
      predicted_world, options_.lidar,
      lidar::random_grid_offset(scans_processed_++, options_.lidar.downsample_voxel_m));
  std::vector<Eigen::Vector3d> body, lidar_points;
  body.reserve(used.size());
  lidar_points.reserve(used.size());
  for (const size_t i : used) {
    body.push_back(all_body[i]);
    lidar_points.push_back(valid[i].position);
  }
  const std::vector<Eigen::Matrix3d> body_cov =
      lidar::imu_frame_covariances(lidar_points, imu_T_lidar_.linear(), options_.lidar_update);
  r.timings.preprocess_ms += ms_since(t0);

  r.points_used = used.size();
  if (static_cast<int>(used.size()) < options_.limits.min_points) {
    r.status = FrameStatus::imu_only;
    r.reason = "only " + std::to_string(used.size()) +
               " usable points (NaN, inside the blind distance or out of range)";
    drop("lidar: too few usable points");
    r.state = state_;
    r.covariance = covariance_;
    r.degeneracy.degenerate = true;
    r.timings.total_ms = ms_since(frame_start);
    results_.push_back(std::move(r));
    smoother_.add(predicted, predicted_cov, state_, covariance_, true);
    return;
  }

  t0 = Clock::now();
  // The frame lays no map: its update's state was invalid, or the start moved (the map
  // restarts with the next frame, undistorted at the new speed).
  bool lays_no_map = false;
  Eigen::Matrix3d tie_weak = Eigen::Matrix3d::Zero();  // the map offset's tie (below)
  if (!map_started_) {
    r.status = FrameStatus::first_frame;
    if (options_.start_motion.enable && !start_checked_) first_scan_ = FirstScan{body, state_};
  } else if (first_scan_ && check_start_motion(body, r)) {
    lays_no_map = true;
  } else {
    const Snapshot prior = snapshot();
    lidar::PointToPlaneOptions update_options = options_.lidar_update;
    update_options.min_information =
        lidar::weak_direction_floor(update_options, weak_floor_);
    if (gnss_ && gnss_->georeferenced()) {
      update_options.min_information =
          std::max(update_options.min_information, gnss_->options().lidar_min_information);
    }
    // Once the GNSS resolves the map offset, a weak direction of p - m is left to it: nothing
    // is frozen or held then.
    const bool gnss_holds_map = gnss_ && map_offset_estimated();
    if (gnss_holds_map) update_options.freeze_weak_motion = esikf::WeakMotionFreeze::off;
    lidar::PointToPlaneModel model(*map_, body, body_cov, covariance_, update_options,
                                   map_offset_estimated());
    const bool was_held = lidar::holds_accel_bias(options_.lidar_update, accel_bias_hold_);
    accel_bias_hold_ = lidar::next_accel_bias_hold(options_.lidar_update, accel_bias_hold_,
                                                   state_.R, state_.gravity);
    if (was_held && accel_bias_hold_.turned) {
      events_.push_back("horizontal accelerometer bias estimated from " + state_.t.to_iso_gpst() +
                        " on (the rig has turned)");
    }
    model.hold_horizontal_accel_bias(
        !gnss_holds_map && lidar::holds_accel_bias(options_.lidar_update, accel_bias_hold_));
    const esikf::UpdateResult u =
        esikf::iterated_update(state_, covariance_, model, options_.update, tdcp_anchor());
    r.points_matched = model.matched();
    r.iterations = u.iterations;
    if (!esikf::is_valid(state_) || !covariance_.allFinite()) {
      restore(prior);
      lays_no_map = true;
      r.status = FrameStatus::imu_only;
      r.reason = "LiDAR update produced an invalid state; kept the prediction";
    } else if (!u.applied || static_cast<int>(model.matched()) < options_.limits.min_matches) {
      if (u.applied) restore(prior);
      r.status = FrameStatus::imu_only;
      r.reason = "only " + std::to_string(model.matched()) + " plane matches";
    } else {
      r.status = FrameStatus::ok;
    }
    r.degeneracy = degeneracy_.add(r.status == FrameStatus::ok ? u.information
                                                               : esikf::Covariance::Zero());
    last_degeneracy_ = r.degeneracy;
    weak_floor_ = lidar::next_weak_floor_state(options_.lidar_update, weak_floor_,
                                               r.degeneracy.smoothed_position);
    if (map_offset_estimated()) {
      set_map_offset_walk();
      // The map this frame lays (below) is placed at the pose along its weak directions.
      const bool long_stretch = lio_weak_stretch_long_enough(r.t, r.degeneracy.smoothed_position);
      if (!lays_no_map && long_stretch) {
        tie_weak = weak_map_directions(
            r.status == FrameStatus::ok ? u.information : esikf::Covariance::Zero(),
            gnss_ ? gnss_->options().map_offset_follow_information
                  : update_options.min_information);
      }
    }
  }
  r.timings.update_ms = ms_since(t0);
  smoother_.add(predicted, predicted_cov, state_, covariance_, true);
  tie_map_offset(tie_weak);  // after the node: it changes the offset from here on

  t0 = Clock::now();
  // imu_only frames extend the map too (as FAST-LIVO2 does): without it a map that lost
  // contact, or the first seconds of one, would never grow planes to match against.
  if (r.status != FrameStatus::skipped && !lays_no_map) {
    std::vector<lidar::MapPoint> world;
    world.reserve(body.size());
    const Eigen::Matrix3d rot_cov = covariance_.block<3, 3>(esikf::idx::rot, esikf::idx::rot);
    const Eigen::Matrix3d pos_cov = lidar::cap_covariance(
        esikf::map_relative_position_covariance(covariance_, map_offset_estimated()),
        options_.voxel_map.laid_position_sigma_max_m);
    const Eigen::Vector3d map_p = state_.p - state_.map_offset;  // the pose in the map's frame
    for (size_t i = 0; i < body.size(); ++i) {
      const Eigen::Matrix3d Rp_hat = state_.R * hat(body[i]);
      world.push_back(lidar::MapPoint{
          state_.R * body[i] + map_p,
          state_.R * body_cov[i] * state_.R.transpose() + Rp_hat * rot_cov * Rp_hat.transpose() +
              pos_cov});
    }
    map_->insert(world);
    map_started_ = true;
    if (diff_seconds(r.t, last_sliding_) > options_.limits.sliding_map_every_s) {
      map_->remove_far_from(map_p);
      last_sliding_ = r.t;
    }
  }
  r.timings.map_ms = ms_since(t0);
  r.timings.total_ms = ms_since(frame_start);

  // The output cloud: every valid return, undistorted like `body` (relative to the
  // propagated scan-end pose) and placed in G with the posterior.
  r.points_world.reserve(all_body.size());
  r.intensities.reserve(all_body.size());
  for (size_t i = 0; i < all_body.size(); ++i) {
    r.points_world.push_back((state_.R * all_body[i] + state_.p).cast<float>());
    r.intensities.push_back(valid[i].intensity);
  }
  r.state = state_;
  r.covariance = covariance_;
  if (gnss_) {
    // last_imu_ is the IMU sample at the scan end, or interpolated there from the one before
    // it and the next: two samples back its noise is independent.
    gnss_->add_livo(fusion::LivoSample{state_.t, state_.R, state_.p, state_.v,
                                       last_imu_.gyro - state_.gyro_bias, imu_velocity_gain_,
                                       gyro_two_before_ - state_.gyro_bias});
  }
  results_.push_back(std::move(r));
}

bool Estimator::check_start_motion(const std::vector<Eigen::Vector3d>& body, FrameResult& r) {
  const FirstScan first = std::move(*first_scan_);
  first_scan_.reset();
  start_checked_ = true;
  const double dt = diff_seconds(state_.t, first.state.t);
  if (dt <= 0.0) return false;
  const Eigen::Matrix3d R1t = first.state.R.transpose();
  const lidar::StartMotion m = lidar::register_start_scans(
      first.body, body, R1t * state_.R, R1t * (state_.p - first.state.p), options_.start_motion,
      options_.voxel_map, options_.lidar_update);
  if (!m.measured) {
    events_.push_back("start motion not measured at " + state_.t.to_iso_gpst() + ": " + m.reason);
    start_speed_unknown_ = gnss_ && options_.start_motion.gnss_speed;
    start_checked_at_ = state_.t;
    return false;
  }
  const Eigen::Vector3d displacement = first.state.R * m.translation;
  const Eigen::Vector3d velocity = displacement / dt;
  if (velocity.norm() < options_.start_motion.min_speed_mps) return false;
  // A moving start: the pose and velocity the scans say, the velocity's prior reset to their
  // sigma; the two scans were undistorted as if standing, so the map starts over.
  state_.p = first.state.p + displacement;
  const double sv = options_.start_motion.velocity_sigma_mps;
  restart_at_velocity(velocity, Eigen::Matrix3d::Identity() * sv * sv);
  std::ostringstream msg;
  msg << "moving start: " << velocity.norm() << " m/s between the first two scans (lambda_min "
      << static_cast<int>(m.lambda_min_position) << " m^-2); velocity set, map restarted";
  events_.push_back(msg.str() + " at " + state_.t.to_iso_gpst());
  r.status = FrameStatus::imu_only;
  r.reason = msg.str();
  return true;
}

void Estimator::restart_at_velocity(const Eigen::Vector3d& velocity,
                                    const Eigen::Matrix3d& covariance) {
  state_.v = velocity;
  covariance_.middleRows<3>(esikf::idx::vel).setZero();
  covariance_.middleCols<3>(esikf::idx::vel).setZero();
  covariance_.block<3, 3>(esikf::idx::vel, esikf::idx::vel) = covariance;
  map_ = std::make_unique<lidar::VoxelMap>(options_.voxel_map);
  map_started_ = false;
}

void Estimator::check_gnss_start_speed(const GnssEpoch& epoch) {
  const std::optional<Eigen::Vector3d> gnss_velocity = gnss_->bootstrap_velocity_enu(epoch.t);
  if (!gnss_velocity) {
    if (diff_seconds(state_.t, start_checked_at_) > options_.start_motion.gnss_wait_s) {
      start_speed_unknown_ = false;
      events_.push_back("start motion unknown at " + state_.t.to_iso_gpst() +
                        ": no GNSS velocity within start_motion.gnss_wait_s of the start; "
                        "the initialiser's velocity is kept");
    }
    return;
  }
  start_speed_unknown_ = false;
  const lidar::GnssStartVelocity start = lidar::start_velocity_from_gnss(
      state_.R, -state_.gravity, *gnss_velocity, state_.v, options_.start_motion);
  if (!start.set) {
    events_.push_back("start motion by GNSS at " + state_.t.to_iso_gpst() + ": " + start.reason +
                      "; the odometry's velocity is kept");
    return;
  }
  restart_at_velocity(start.velocity_G, start.covariance);
  // The frames so far moved at the initialiser's velocity: no speed to match GNSS against.
  gnss_->forget_livo_history();
  start_tilt_due_ = options_.start_motion.gnss_tilt_fit_s > 0.0;
  start_restarted_at_ = state_.t;
  start_G_R_enu_ = start.G_R_enu;
  std::ostringstream msg;
  msg.precision(4);
  msg << "moving start from GNSS: " << start.velocity_G.norm()
      << " m/s (the Doppler speed along the forward axis; the scans could not tell) at "
      << state_.t.to_iso_gpst() << "; velocity set, map restarted";
  events_.push_back(msg.str());
}

void Estimator::check_gnss_start_tilt() {
  if (diff_seconds(state_.t, start_restarted_at_) < options_.start_motion.gnss_tilt_fit_s) return;
  start_tilt_due_ = false;
  const std::optional<fusion::GnssFusion::BootstrapRates> rates = gnss_->bootstrap_rates();
  if (!rates) {
    events_.push_back("start tilt not checked at " + state_.t.to_iso_gpst() +
                      ": too few GNSS velocities since the moving start");
    return;
  }
  // What the platform did (GNSS, turned into G) minus what the propagation made of it: the
  // gravity's error, whose horizontal part is the start's tilt (the vertical the LiDAR holds).
  const Eigen::Vector3d up = -state_.gravity.normalized();
  Eigen::Vector3d correction =
      start_G_R_enu_ * rates->gnss_acceleration_enu - rates->imu_gain_rate_G;
  correction -= correction.dot(up) * up;
  const double g = state_.gravity.norm();
  // G re-levelled about the current position: the attitude turns by what takes the corrected
  // gravity onto G's, so gravity stays where G (and the GNSS velocity's turn into G) has it.
  // The map, laid at the old tilt, starts over.
  const Eigen::Vector3d corrected = (state_.gravity + correction).normalized();
  const Eigen::Matrix3d relevel =
      Eigen::Quaterniond::FromTwoVectors(corrected, state_.gravity.normalized()).toRotationMatrix();
  state_.R = relevel * state_.R;
  const Eigen::Matrix3d velocity_cov = covariance_.block<3, 3>(esikf::idx::vel, esikf::idx::vel);
  restart_at_velocity(start_G_R_enu_ * rates->gnss_velocity_enu, velocity_cov);
  gnss_->forget_livo_history();  // the frames so far carry the old tilt's velocity drift
  std::ostringstream msg;
  msg.precision(3);
  msg << "start tilt from GNSS at " << state_.t.to_iso_gpst() << ": gravity turned by "
      << 1e3 * std::atan2(correction.norm(), g) << " mrad (velocity change by GNSS against the "
      << "IMU's over " << rates->span_s << " s, " << rates->gnss_samples
      << " epochs); velocity set again, map restarted";
  events_.push_back(msg.str());
}

}  // namespace livgo
