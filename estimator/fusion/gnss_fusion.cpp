#include "estimator/fusion/gnss_fusion.hpp"

#include "core/statistics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/lie.hpp"
#include "core/rtklib/atmosphere.hpp"
#include "core/rtklib/navigation.hpp"
#include "estimator/fusion/gnss_update_model.hpp"
#include "estimator/gnss/integrity.hpp"

namespace livgo::fusion {

namespace idx = esikf::idx;
using gnss::MeasurementType;
using gnss::Outcome;

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

size_t type_index(MeasurementType type) { return static_cast<size_t>(type); }

// What the rotation adds to the velocity at `lever` on a LIVO sample (G frame).
Eigen::Vector3d lever_arm_velocity(const LivoSample& s, const Eigen::Vector3d& lever) {
  return s.R * s.omega.cross(lever);
}
// Velocity of the antenna at `lever` on a LIVO sample: what the GNSS Doppler measures.
Eigen::Vector3d antenna_velocity(const LivoSample& s, const Eigen::Vector3d& lever) {
  return s.v + lever_arm_velocity(s, lever);
}
double antenna_speed(const LivoSample& s, const Eigen::Vector3d& lever) {
  return antenna_velocity(s, lever).norm();
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}



}  // namespace

const char* to_string(Rejection rejection) {
  switch (rejection) {
    case Rejection::dual:
      return "dual";
    case Rejection::chi2:
      return "chi2";
    case Rejection::none:
      return "none";
  }
  return "?";
}

const char* to_string(FusionMode mode) {
  switch (mode) {
    case FusionMode::none:
      return "none";
    case FusionMode::A:
      return "A";
    case FusionMode::B:
      return "B";
  }
  return "?";
}

void GnssFusionOptions::bind(ConfigSection& s) {
  s.field("enable", enable, "tightly coupled GNSS updates (needs GNSS topics or --obs/--nav)");
  s.field("use_doppler", use_doppler, "Doppler rows");
  s.field("doppler_iono_free", doppler_iono_free,
          "Doppler rows from two signals' iono-free combination where a second signal has one");
  s.field("use_tdcp", use_tdcp, "TDCP rows against the previous epoch (the anchor)");
  s.field("tdcp_anchor_uncertainty", tdcp_anchor_uncertainty,
          "the TDCP anchor keeps its uncertainty and correlation with the state (false: exact)");
  s.field("use_pseudorange", use_pseudorange, "pseudorange rows (absolute position, clocks)");
  s.field("rejection", rejection,
          EnumNames<Rejection>{{"dual", Rejection::dual},
                               {"chi2", Rejection::chi2},
                               {"none", Rejection::none}},
          "dual: Mode A/B by degeneracy; chi2: always gate; none: no gate (RAIM only)");
  s.field("chi2_probability", chi2_probability, "Mode A gate probability (1 dof)");
  s.field("mode_b_gate_sigmas", mode_b_gate_sigmas,
          "Mode B still drops innovations beyond this many sigmas of the prior (0: none)");
  s.field("mode_threshold", mode_threshold,
          "lambda_th on the smoothed lambda_min, m^-2; <= 0: degeneracy.threshold");
  s.field("max_rejected_fraction", max_rejected_fraction,
          "Mode A rejecting more of an epoch's pseudoranges than this ...");
  s.field("max_rejecting_epochs", max_rejecting_epochs, "... this many epochs in a row: Mode B");
  s.field("max_latency_s", max_latency_s, "how late a GNSS epoch may arrive after its time");
  s.field("init_retry_s", init_retry_s, "bootstrap: seconds between initialisation attempts");
  s.field("bootstrap_window_s", bootstrap_window_s, "bootstrap: GNSS history kept, s");
  s.field("clock_reseed_m", clock_reseed_m, "common pseudorange innovation that re-seeds a clock");
  s.field("clock_reseed_sigma_m", clock_reseed_sigma_m, "clock sigma after a re-seed");
  s.field("follow_gravity", follow_gravity,
          "E_R_G's tilt follows the filter's gravity instead of the alignment's");
  s.field("observe_gravity_tilt", observe_gravity_tilt,
          "with follow_gravity: the GNSS rows' Jacobian includes E_R_G's dependence on the "
          "gravity (far positions correct its tilt)");
  s.field("refine_alignment", refine_alignment,
          "re-solve E_T_G and the lever arm over the run as it goes on");
  s.field("refine_every_s", refine_every_s, "seconds between refinements");
  s.field("refine_on_map_pose", refine_on_map_pose,
          "refinement samples take the pose in the map's frame (p - map offset), not p");
  s.field("refine_time_offset", refine_time_offset, "re-estimate the time offset as well");
  s.field("time_window_s", time_window_s, "speed history the time-offset refinement uses, s");
  s.field("time_refine_ratio", time_refine_ratio,
          "a refined offset is taken when its speed misfit is below this times the current's");
  s.field("refine_sample_s", refine_sample_s, "one refinement sample per this many seconds");
  s.field("map_offset_walk_horizontal_m", map_offset_walk_horizontal_m,
          "after the georeference the LiDAR map's offset from G random-walks this fast, "
          "m/sqrt(s); 0 with the vertical: the map is absolute (the paper)");
  s.field("map_offset_walk_vertical_m", map_offset_walk_vertical_m,
          "the same for the map's height, m/sqrt(s)");
  s.field("map_offset_walk_structured_scale", map_offset_walk_structured_scale,
          "the walk rates apply while the LiDAR is degenerate, times this otherwise");
  s.field("map_offset_follow_information", map_offset_follow_information,
          "position directions with less LiDAR information than this (m^-2) give the map "
          "offset the position's error every frame (0: off)");
  s.field("lidar_min_information", lidar_min_information,
          "after the georeference, the LiDAR's weak-direction floor is at least this, m^-2 "
          "(0: lidar_update.min_information)");
  s.section("spp", spp);
  s.section("bootstrap_filter", bootstrap_filter);
  s.section("levelled_ionosphere", levelled_ionosphere);
  s.section("time_calibration", time_calibration);
  s.section("alignment", alignment);
  s.section("lever_arm_calibration", lever_arm_calibration);
}

GnssFusion::GnssFusion(GnssFusionOptions options, Eigen::Vector3d lever_arm_guess,
                       double default_mode_threshold)
    : options_(std::move(options)),
      lever_arm_guess_(std::move(lever_arm_guess)),
      mode_threshold_(options_.mode_threshold > 0.0 ? options_.mode_threshold
                                                    : default_mode_threshold),
      navigation_(std::make_unique<rtk::Navigation>()),
      lever_arm_calibration_(options_.lever_arm_calibration),
      second_signals_(gnss::parse_signals(options_.spp.second_signals, "gnss.spp.second_signals")),
      slips_(options_.bootstrap_filter.cycle_slip) {
  ionosphere_leveller_ = gnss::IonosphereLeveller(options_.levelled_ionosphere, options_.spp);
  // The filters keep a reference to the navigation set: it stays this object, reassigned.
  bootstrap_filter_ =
      std::make_unique<gnss::GnssFilter>(*navigation_, options_.spp, options_.bootstrap_filter);
}

GnssFusion::~GnssFusion() = default;

// ---- navigation data ------------------------------------------------------------------------

void GnssFusion::add_ephemeris(const rtk::KeplerEphemeris& e) {
  if (navigation_fixed_) return;
  // Drivers repeat the broadcast every few seconds: keep one record per (satellite, toe, iode).
  for (const auto& k : kepler_) {
    if (k.sat == e.sat && k.toe == e.toe && k.iode == e.iode) return;
  }
  kepler_.push_back(e);
  navigation_dirty_ = true;
}

void GnssFusion::add_glonass_ephemeris(const rtk::GlonassEphemeris& e) {
  if (navigation_fixed_) return;
  for (const auto& g : glonass_) {
    if (g.sat == e.sat && g.toe == e.toe) return;
  }
  glonass_.push_back(e);
  navigation_dirty_ = true;
}

void GnssFusion::add_iono(const rtk::KlobucharParameters& klobuchar) {
  if (navigation_fixed_) return;
  klobuchar_ = klobuchar;
  navigation_dirty_ = true;
}

void GnssFusion::set_navigation(rtk::Navigation navigation) {
  *navigation_ = std::move(navigation);
  navigation_fixed_ = true;
  navigation_dirty_ = false;
}

const rtk::Navigation& GnssFusion::navigation() {
  if (navigation_dirty_ && !navigation_fixed_) {
    *navigation_ = rtk::make_navigation(kepler_, glonass_, klobuchar_);
    navigation_dirty_ = false;
  }
  return *navigation_;
}

// ---- bootstrap ------------------------------------------------------------------------------

void GnssFusion::add_livo(const LivoSample& sample) {
  if (georeferenced()) {
    if (!keeps_velocities()) return;
    const Eigen::Vector3d& lever = georeference_->alignment.lever_arm;
    livo_velocities_.push_back({sample.t, antenna_velocity(sample, lever),
                                sample.imu_velocity_gain + lever_arm_velocity(sample, lever),
                                sample.imu_velocity_gain, sample.R * hat(sample.omega),
                                sample.R * hat(sample.omega_instrument)});
    while (diff_seconds(sample.t, livo_velocities_.front().t) > options_.time_window_s + 2.0) {
      livo_velocities_.pop_front();
    }
    return;
  }
  if (!livo_.empty() && !(livo_.back().t < sample.t)) return;
  livo_.push_back(sample);
  while (livo_.size() > 2 &&
         diff_seconds(sample.t, livo_.front().t) > options_.bootstrap_window_s + 5.0) {
    livo_.pop_front();
  }
}

std::optional<LivoSample> GnssFusion::livo_at(Time t) const {
  if (livo_.size() < 2 || t < livo_.front().t || livo_.back().t < t) return std::nullopt;
  const auto after = std::lower_bound(livo_.begin(), livo_.end(), t,
                                      [](const LivoSample& s, Time v) { return s.t < v; });
  if (after == livo_.begin()) return *after;
  const LivoSample& a = *(after - 1);
  const LivoSample& b = *after;
  const double span = diff_seconds(b.t, a.t);
  const double w = span > 0.0 ? diff_seconds(t, a.t) / span : 0.0;
  LivoSample s;
  s.t = t;
  s.R = a.R * so3::exp(w * so3::log(a.R.transpose() * b.R));
  s.p = (1.0 - w) * a.p + w * b.p;
  s.v = (1.0 - w) * a.v + w * b.v;
  s.omega = (1.0 - w) * a.omega + w * b.omega;
  return s;
}

void GnssFusion::level_ionosphere(GnssEpoch& epoch) {
  ionosphere_leveller_.annotate(epoch, navigation());
}

bool GnssFusion::add_bootstrap_epoch(const GnssEpoch& epoch, const Eigen::Vector3d& gravity_G) {
  if (georeferenced()) return false;
  ++bootstrap_epochs_;
  navigation();  // rebuilt before the filter reads it
  const gnss::FilterEpoch f = bootstrap_filter_->process(epoch);
  if (!f.valid() || !f.spp.valid()) {
    if (bootstrap_.empty()) {
      bootstrap_status_ = "no GNSS solution yet (" + std::string(gnss::to_string(f.status)) +
                          (f.note.empty() ? "" : ": " + f.note) + "; SPP " +
                          gnss::to_string(f.spp.status) + ")";
    }
  } else {
    if (!enu_) enu_.emplace(geo::ecef_to_geodetic(f.position_ecef));
    const Eigen::Matrix3d& R = enu_->rotation_from_ecef();
    BootstrapEpoch b;
    b.t_gnss = epoch.t;
    b.antenna_enu = enu_->from_ecef(f.position_ecef);
    b.covariance = R * f.position_covariance * R.transpose();
    // The epoch's own Doppler velocity, not the filter's: a constant-velocity filter lags
    // behind accelerations, which DTW would read as a time offset. (Urban's early 58 ms error
    // was the odometry's start-up lag instead, which the later re-calibration removes.)
    b.has_speed = f.spp.has_velocity;
    b.speed_mps = f.spp.velocity_ecef.norm();
    b.velocity_enu = R * f.spp.velocity_ecef;
    bootstrap_.push_back(b);
    while (diff_seconds(epoch.t, bootstrap_.front().t_gnss) > options_.bootstrap_window_s) {
      bootstrap_.pop_front();
    }
  }
  if (bootstrap_.empty()) return false;
  if (last_attempt_ && diff_seconds(epoch.t, *last_attempt_) < options_.init_retry_s) return false;
  last_attempt_ = epoch.t;
  return try_initialize(gravity_G, epoch.t);
}

std::optional<Eigen::Vector3d> GnssFusion::bootstrap_velocity_enu(Time t_gnss) const {
  if (bootstrap_.empty() || !bootstrap_.back().has_speed || bootstrap_.back().t_gnss != t_gnss) {
    return std::nullopt;
  }
  return bootstrap_.back().velocity_enu;
}

namespace {
// Least-squares line y = a + b (t - t_end) through (t, y): returns {a, b}.
std::pair<Eigen::Vector3d, Eigen::Vector3d> fit_line(
    const std::vector<std::pair<double, Eigen::Vector3d>>& samples, double t_end) {
  double st = 0, stt = 0;
  Eigen::Vector3d sy = Eigen::Vector3d::Zero(), sty = Eigen::Vector3d::Zero();
  for (const auto& [t, y] : samples) {
    const double u = t - t_end;
    st += u;
    stt += u * u;
    sy += y;
    sty += u * y;
  }
  const double n = static_cast<double>(samples.size());
  const double det = n * stt - st * st;
  const Eigen::Vector3d slope = (n * sty - st * sy) / det;
  return {(sy - slope * st) / n, slope};
}
}  // namespace

std::optional<GnssFusion::BootstrapRates> GnssFusion::bootstrap_rates(int min_samples) const {
  if (static_cast<int>(livo_.size()) < min_samples) return std::nullopt;
  const Time t0 = livo_.front().t, t1 = livo_.back().t;
  std::vector<std::pair<double, Eigen::Vector3d>> gain, velocity;
  for (const auto& s : livo_) gain.emplace_back(diff_seconds(s.t, t0), s.imu_velocity_gain);
  for (const auto& b : bootstrap_) {
    if (b.has_speed && !(b.t_gnss < t0) && !(t1 < b.t_gnss)) {
      velocity.emplace_back(diff_seconds(b.t_gnss, t0), b.velocity_enu);
    }
  }
  if (static_cast<int>(velocity.size()) < min_samples) return std::nullopt;
  BootstrapRates out;
  out.span_s = diff_seconds(t1, t0);
  out.gnss_samples = static_cast<int>(velocity.size());
  out.imu_gain_rate_G = fit_line(gain, out.span_s).second;
  const auto [v_end, a] = fit_line(velocity, velocity.back().first);
  out.gnss_velocity_enu = v_end;
  out.gnss_acceleration_enu = a;
  return out;
}

bool GnssFusion::try_initialize(const Eigen::Vector3d& gravity_G, Time now_gnss) {
  ++init_attempts_;
  if (livo_.size() < 2) {
    bootstrap_status_ = "no LIVO frames yet";
    return false;
  }
  // After a restart of the odometry (a moving start by GNSS) its first seconds still settle
  // (biases, the tilt just corrected): velocity fits over them claimed a few ms and were
  // 0.1 s off on simulated flights. Wait for a full velocity window instead.
  const double restart_wait_s = options_.time_calibration.wait_for_velocity_s;
  if (livo_restarted_ && diff_seconds(livo_.back().t, livo_.front().t) < restart_wait_s) {
    bootstrap_status_ = "time calibration: waiting for " + std::to_string(restart_wait_s) +
                        " s of odometry after its restart";
    return false;
  }
  // Speeds on one axis of seconds; the antenna's, so the lever arm's rotation term matches.
  const Time t0 = livo_.front().t;
  std::vector<SpeedSample> livo_speed, gnss_speed;
  for (const auto& s : livo_) {
    livo_speed.push_back({diff_seconds(s.t, t0), antenna_speed(s, lever_arm_guess_)});
  }
  for (const auto& b : bootstrap_) {
    if (b.has_speed) gnss_speed.push_back({diff_seconds(b.t_gnss, t0), b.speed_mps});
  }
  TimeOffsetEstimate offset =
      estimate_time_offset(livo_speed, gnss_speed, options_.time_calibration);
  // A speed misfit still falling at the edge of the DTW's refinement window: no offset to
  // georeference on, but a start for the velocity fit below (which has its own window).
  const bool speed_fit_at_edge = !offset.ok && offset.at_search_edge;
  if (!offset.ok && !speed_fit_at_edge) {
    bootstrap_status_ = "time calibration: " + offset.reason;
    return false;
  }
  // The bootstrap epochs paired with the LIVO pose at their LIVO time, and the alignment.
  struct Aligned {
    std::vector<std::pair<Time, AlignmentSample>> samples;  // LIVO time, sample
    AlignmentResult alignment;
  };
  auto align = [&](double offset_s) {
    Aligned out;
    std::vector<AlignmentSample> samples;
    for (const auto& b : bootstrap_) {
      const Time t_livo = b.t_gnss.add_seconds(-offset_s);
      const auto s = livo_at(t_livo);
      if (!s) continue;
      AlignmentSample a;
      a.G_R_I = s->R;
      a.G_p_I = s->p;
      a.E_p_r = b.antenna_enu;
      a.covariance = b.covariance;
      samples.push_back(a);
      out.samples.emplace_back(t_livo, a);
    }
    out.alignment = align_to_enu(samples, gravity_G, lever_arm_guess_, options_.alignment);
    return out;
  };
  Aligned aligned = align(offset.offset_s);
  const AlignmentResult& alignment = aligned.alignment;
  if (!alignment.ok) {
    bootstrap_status_ = "alignment: " + alignment.reason;
    return false;
  }
  // With E_R_G known, the velocity vectors time the offset better than the speed (turns at
  // constant speed). By default against the IMU's own velocity changes, not the odometry's
  // velocity: while the LIO starts its velocity lags the motion (the speed DTW read 0.093 s on
  // the UAV flight and 0.062 s on the urban drive for a true 0.12 s; the IMU's changes 0.1205
  // and 0.127 s).
  {
    const TimeCalibrationOptions& tc = options_.time_calibration;
    std::vector<VelocitySample> livo_velocity, gnss_velocity;
    for (const auto& s : livo_) {
      const Eigen::Vector3d v = tc.fits_imu_velocity()
                                    ? s.imu_velocity_gain + lever_arm_velocity(s, alignment.lever_arm)
                                    : antenna_velocity(s, alignment.lever_arm);
      livo_velocity.push_back({diff_seconds(s.t, t0), alignment.E_R_G * v});
    }
    for (const auto& b : bootstrap_) {
      if (b.has_speed) gnss_velocity.push_back({diff_seconds(b.t_gnss, t0), b.velocity_enu});
    }
    // Around the speed DTW's offset; after a restart of the odometry (a flight at cruise) over
    // the whole band: there the DTW can be half a second off (speed changes of tenths of m/s
    // against an odometry speed error about as large), and a window around it holds a local
    // minimum of the velocity misfit (seed 2: -0.380 s at a 2.8 ms "sigma", truth 0.12 s).
    TimeCalibrationOptions whole_band = tc;
    whole_band.velocity_window_s = tc.max_offset_s;
    TimeOffsetEstimate by_velocity =
        livo_restarted_ ? refine_time_offset(livo_velocity, gnss_velocity, 0.0, whole_band)
                        : refine_time_offset(livo_velocity, gnss_velocity, offset.offset_s, tc);
    bool timed = false;
    auto take = [&](const TimeOffsetEstimate& estimate) {
      Aligned again = align(estimate.offset_s);
      if (!again.alignment.ok) return false;
      offset = estimate;
      aligned = std::move(again);
      return true;
    };
    if (by_velocity.ok) timed = take(by_velocity);
    if (!first_speed_calibration_) first_speed_calibration_ = now_gnss;
    const double waited = diff_seconds(now_gnss, *first_speed_calibration_);
    if (!timed && waited < tc.wait_for_velocity_s) {
      bootstrap_status_ = "time calibration: waiting for turns or speed changes to time the "
                          "offset by the velocity (" + by_velocity.reason + ")";
      return false;
    }
    if (!timed && by_velocity.at_search_edge && !livo_restarted_) {  // else searched already
      by_velocity = refine_time_offset(livo_velocity, gnss_velocity, 0.0, whole_band);
    }
    if (!timed && by_velocity.samples >= 3 && !by_velocity.at_search_edge &&
        by_velocity.sigma_s <= tc.max_velocity_sigma_after_wait_s) {
      timed = take(by_velocity);
    }
    if (!timed && speed_fit_at_edge) {
      bootstrap_status_ = "time calibration: " + offset.reason + "; the velocity fit: " +
                          by_velocity.reason;
      return false;
    }
  }
  Georeference g;
  g.enu_origin = enu_->origin();
  g.time_offset_s = offset.offset_s;
  g.time_calibration = offset;
  g.alignment = alignment;
  g.initialized_at = now_gnss.add_seconds(-offset.offset_s);
  g.bootstrap_samples = aligned.samples;
  georeference_ = g;
  G_to_ecef_ = gnss::local_to_ecef(alignment.E_R_G, alignment.E_p_G, *enu_);
  bootstrap_status_.clear();
  // The bootstrap's samples start the refinement's set.
  for (const auto& [t, a] : aligned.samples) refine_samples_.push_back(a);
  last_refine_ = now_gnss;
  last_refine_sample_ = now_gnss;
  bootstrap_.clear();
  livo_.clear();
  if (!options_.refine_alignment) bootstrap_filter_.reset();
  return true;
}

void GnssFusion::anchor_to_newest_fix(esikf::State& x, esikf::Covariance& P) {
  georeference_->fix_correction_G =
      condition_on_fix(georeference_->alignment, georeference_->bootstrap_samples.back().second,
                       x, P, estimates_map_offset());
  georeference_->conditioned_at = x.t;
}

Time GnssFusion::livo_time(const GnssEpoch& epoch) const {
  return epoch.t.add_seconds(georeference_ ? -georeference_->time_offset_s : 0.0);
}

Eigen::Vector3d GnssFusion::to_enu(const Eigen::Vector3d& G_p) const {
  return georeference_->alignment.E_R_G * G_p + georeference_->alignment.E_p_G;
}
Eigen::Matrix3d GnssFusion::to_enu_rotation(const Eigen::Matrix3d& G_R) const {
  return georeference_->alignment.E_R_G * G_R;
}

// ---- updates --------------------------------------------------------------------------------

void GnssFusion::recalibrate_time_offset(Time now) {
  if (!options_.refine_time_offset || livo_velocities_.size() < 2 || gnss_velocities_.size() < 2) return;
  const Time t0 = livo_velocities_.front().t;
  // First by the velocity vectors in ENU (the alignment is known by now): turns time the
  // offset where speed alone cannot, at constant speed. The fused velocity is partly the
  // Doppler rows' own, read at the offset in use, and a fit against it is pulled toward that
  // offset; the IMU's own velocity changes, high-passed, are not.
  const TimeCalibrationOptions& tc = options_.time_calibration;
  std::vector<VelocitySample> livo_velocity, gnss_velocity;
  const Eigen::Matrix3d& E_R_G = georeference_->alignment.E_R_G;
  for (const auto& s : livo_velocities_) {
    livo_velocity.push_back(
        {diff_seconds(s.t, t0), E_R_G * (tc.fits_imu_velocity() ? s.imu_only : s.velocity)});
  }
  for (const auto& s : gnss_velocities_) gnss_velocity.push_back({diff_seconds(s.t, t0), s.velocity});
  const TimeOffsetEstimate by_velocity =
      refine_time_offset(livo_velocity, gnss_velocity, georeference_->time_offset_s, tc);
  if (by_velocity.ok) {
    georeference_->time_offset_s = by_velocity.offset_s;
    georeference_->time_calibration = by_velocity;
    time_offset_refinements_.push_back({now, by_velocity, georeference_->time_offset_s});
    return;
  }
  // Else the speed DTW again, as at the start.
  std::vector<SpeedSample> livo, gnss;
  for (const auto& s : livo_velocities_) livo.push_back({diff_seconds(s.t, t0), s.velocity.norm()});
  for (const auto& s : gnss_velocities_) gnss.push_back({diff_seconds(s.t, t0), s.velocity.norm()});
  const TimeOffsetEstimate e = estimate_time_offset(livo, gnss, options_.time_calibration);
  if (!e.ok) {
    time_offset_refinements_.push_back({now, by_velocity, georeference_->time_offset_s});
    return;
  }
  // Only a clearly better fit replaces the offset in use: at near-constant speed (a UAV at
  // cruise) the misfit curve is flat and its minimum wanders with the noise.
  const double current = speed_misfit_mps(livo, gnss, georeference_->time_offset_s);
  if (e.rms_mps < options_.time_refine_ratio * current) {
    georeference_->time_offset_s = e.offset_s;
    georeference_->time_calibration = e;
  }
  time_offset_refinements_.push_back({now, e, georeference_->time_offset_s});
}

void GnssFusion::calibrate_lever_arm() {
  if (livo_velocities_.size() < 2 || gnss_velocities_.size() < 2) return;
  const Time t0 = livo_velocities_.front().t;
  const Eigen::Matrix3d& E_R_G = georeference_->alignment.E_R_G;
  std::vector<LeverArmLivoSample> livo;
  livo.reserve(livo_velocities_.size());
  for (const auto& s : livo_velocities_) {
    livo.push_back({diff_seconds(s.t, t0), E_R_G * s.imu_gain, E_R_G * s.rate_matrix,
                    E_R_G * s.instrument_matrix});
  }
  std::vector<VelocitySample> gnss;  // at their LIVO times
  gnss.reserve(gnss_velocities_.size());
  const double offset = georeference_->time_offset_s;
  for (const auto& s : gnss_velocities_) gnss.push_back({diff_seconds(s.t, t0) - offset, s.velocity});
  const double from = lever_arm_added_until_ ? diff_seconds(*lever_arm_added_until_, t0) : -1e9;
  const double to = livo.back().t_s - options_.lever_arm_calibration.high_pass_half_window_s - 0.5;
  if (!(to > from)) return;
  lever_arm_calibration_.add(livo, gnss, from, to);
  lever_arm_added_until_ = t0.add_seconds(to);
  georeference_->lever_arm_from_velocity = lever_arm_calibration_.estimate(lever_arm_guess_);
}

Eigen::Vector3d GnssFusion::lever_arm_in_use() const {
  const auto& calibration = options_.lever_arm_calibration;
  if (!calibration.apply || !georeference_) return lever_arm_guess_;
  const LeverArmEstimate& e = georeference_->lever_arm_from_velocity;
  Eigen::Vector3d lever = lever_arm_guess_;
  if (!e.ok) return lever;
  for (int i = 0; i < 3; ++i) {
    const double sigma = std::sqrt(std::max(0.0, e.covariance(i, i)));
    if (sigma <= calibration.apply_max_sigma_m) lever[i] = e.lever_arm[i];
  }
  return lever;
}

bool GnssFusion::refine(const GnssEpoch& epoch, const esikf::State& prior) {
  if (!options_.refine_alignment || !bootstrap_filter_) return false;
  // The GNSS-only filter runs at the sampling rate only: its cost (about as much as the
  // fusion's own update) is then paid once per sample, not per epoch.
  if (last_refine_sample_ &&
      diff_seconds(epoch.t, *last_refine_sample_) < options_.refine_sample_s - 1e-3) {
    return false;
  }
  const gnss::FilterEpoch f = bootstrap_filter_->process(epoch);
  last_refine_sample_ = epoch.t;
  if (f.valid() && f.spp.valid()) {
    const Eigen::Matrix3d& R = enu_->rotation_from_ecef();
    AlignmentSample a;
    a.G_R_I = prior.R;
    a.G_p_I = options_.refine_on_map_pose ? Eigen::Vector3d(prior.p - prior.map_offset) : prior.p;
    a.E_p_r = enu_->from_ecef(f.position_ecef);
    a.covariance = R * f.position_covariance * R.transpose();
    pending_sample_ = a;  // kept if this epoch's update finds its GNSS clean (see update())
  }
  if (last_refine_ && diff_seconds(epoch.t, *last_refine_) < options_.refine_every_s) return false;
  last_refine_ = epoch.t;
  if (options_.refine_time_offset) recalibrate_time_offset(prior.t);
  if (options_.lever_arm_calibration.enable) calibrate_lever_arm();
  const AlignmentResult alignment =
      align_to_enu(refine_samples_, prior.gravity, lever_arm_in_use(), options_.alignment);
  if (!alignment.ok) return false;
  georeference_->alignment = alignment;
  G_to_ecef_ = gnss::local_to_ecef(alignment.E_R_G, alignment.E_p_G, *enu_);
  ++refinements_;
  // The TDCP anchor was placed with the old map: restart it.
  last_update_.reset();
  return true;
}

void GnssFusion::decorrelate_anchor(int column) {
  if (anchor_block_.size() > 0) anchor_block_.cross.row(column).setZero();
}

void GnssFusion::initialize_clocks(const gnss::SppSolution& spp, esikf::State& x,
                                   esikf::Covariance& P) {
  // Fresh clocks carry no correlation with the rest of the state.
  auto seed = [&](int column, double value, double sigma) {
    P.row(column).setZero();
    P.col(column).setZero();
    decorrelate_anchor(column);
    P(column, column) = sigma * sigma;
    return value;
  };
  const double position_sigma = std::sqrt(std::max(spp.position_covariance.trace(), 1.0));
  for (int k = 0; k < kNumClockSystems; ++k) {
    if (clock_initialized_[static_cast<size_t>(k)] || !spp.clock_estimated[static_cast<size_t>(k)]) {
      continue;
    }
    x.clock_bias_m[k] = seed(idx::clock + k, spp.clock_bias_m[k], 2.0 * position_sigma);
  }
}

std::vector<RowLinearization> GnssFusion::linearize_rows(
    const std::vector<GnssRow>& rows, const esikf::State& x,
    const AntennaGeometry& geometry) const {
  std::vector<RowLinearization> out;
  out.reserve(rows.size());
  const esikf::ConsiderBlock* block = anchor_uncertain() ? &anchor_block_ : nullptr;
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry);
  const auto gravity = antenna_gravity_jacobian(x, geometry, anchor_antenna_G_);
  for (const auto& row : rows) {
    out.push_back(linearize_row(row, x, antenna, anchor_, block, gravity ? &*gravity : nullptr));
  }
  return out;
}

bool GnssFusion::reseed_clocks(const std::vector<GnssRow>& rows,
                               const std::vector<RowLinearization>& prior, esikf::State& x,
                               esikf::Covariance& P, GnssEpochReport& report) const {
  std::array<std::vector<double>, kNumClockSystems> innovations;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].type == RowType::pseudorange) {
      innovations[static_cast<size_t>(rows[i].pseudorange.clock)].push_back(prior[i].residual);
    }
  }
  bool reseeded = false;
  for (int k = 0; k < kNumClockSystems; ++k) {
    const auto& v = innovations[static_cast<size_t>(k)];
    if (v.size() < 2) continue;
    const double m = median(v);
    if (std::abs(m) <= options_.clock_reseed_m) continue;
    x.clock_bias_m[k] += m;
    P(idx::clock + k, idx::clock + k) +=
        options_.clock_reseed_sigma_m * options_.clock_reseed_sigma_m;
    report.clock_reseeded = true;
    report.note = "receiver clock re-seeded by " + std::to_string(m) + " m";
    reseeded = true;
  }
  return reseeded;
}

std::vector<GnssRow> GnssFusion::gate_rows(const std::vector<GnssRow>& rows,
                                           const std::vector<RowLinearization>& prior,
                                           const esikf::Covariance& P, FusionMode mode,
                                           GnssEpochReport& report) {
  const std::vector<int>& columns = gnss_columns();
  Eigen::MatrixXd Pg(columns.size(), columns.size());
  for (size_t i = 0; i < columns.size(); ++i) {
    for (size_t j = 0; j < columns.size(); ++j) Pg(i, j) = P(columns[i], columns[j]);
  }
  // The anchor's share of a TDCP row's innovation variance: 2 H C G^T + G Pa G^T.
  const esikf::ConsiderBlock* block = anchor_uncertain() ? &anchor_block_ : nullptr;
  Eigen::MatrixXd Cg;
  if (block) {
    Cg.resize(static_cast<Eigen::Index>(columns.size()), kAnchorSize);
    for (size_t i = 0; i < columns.size(); ++i) Cg.row(static_cast<Eigen::Index>(i)) = block->cross.row(columns[i]);
  }
  // Mode A: the chi-square gate. Mode B takes what RAIM passed, but not what is impossible
  // given the prior (mode_b_gate_sigmas): without it NLOS that RAIM let through made an
  // always-Mode-B urban drive diverge to kilometres. `none`, the ablation, has no gate at all.
  gnss::ChiSquareThresholds thresholds(options_.chi2_probability);
  const double b = options_.rejection == Rejection::none ? 0.0 : options_.mode_b_gate_sigmas;
  const double limit = mode == FusionMode::A ? thresholds(1)
                       : b > 0.0             ? b * b
                                             : std::numeric_limits<double>::infinity();
  std::vector<GnssRow> accepted;
  int code_rows = 0, code_rejected = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const MeasurementType type = rows[i].type == RowType::pseudorange ? MeasurementType::pseudorange
                                 : rows[i].type == RowType::doppler   ? MeasurementType::doppler
                                                                      : MeasurementType::tdcp;
    if (type == MeasurementType::pseudorange) ++code_rows;
    // The gate sees the noise itself, not the correlation-inflated weight of the update.
    const double v = prior[i].variance / rows[i].variance_scale;
    double S = (prior[i].jacobian * Pg * prior[i].jacobian.transpose())(0, 0) + v;
    if (block && rows[i].type == RowType::tdcp) {
      const auto& G = prior[i].anchor_jacobian;
      S += 2.0 * (prior[i].jacobian * Cg * G.transpose())(0, 0) +
           (G * block->covariance * G.transpose())(0, 0);
    }
    if (!(prior[i].residual * prior[i].residual < limit * S)) {
      report.counts[type_index(type)].add(Outcome::gate);
      if (type == MeasurementType::pseudorange) ++code_rejected;
      continue;
    }
    report.counts[type_index(type)].add(Outcome::used);
    accepted.push_back(rows[i]);
  }
  if (mode == FusionMode::A && code_rows >= 4 &&
      code_rejected > options_.max_rejected_fraction * code_rows) {
    ++rejecting_epochs_;
  } else if (mode == FusionMode::B || code_rows >= 4) {
    rejecting_epochs_ = 0;
  }
  return accepted;
}

GnssEpochReport GnssFusion::update(const GnssEpoch& epoch, const Eigen::Vector3d& gyro,
                                   double lambda_min, esikf::State& x, esikf::Covariance& P,
                                   const esikf::IteratedUpdateOptions& update_options) {
  GnssEpochReport report;
  report.t_gnss = epoch.t;
  report.t_livo = x.t;
  report.lambda_min = lambda_min;
  const rtk::Navigation& nav = navigation();
  // x was propagated to this epoch with the offset in use before the refinement (which may
  // re-time it).
  const double offset_of_x = georeference_->time_offset_s;
  auto t0 = Clock::now();
  report.alignment_refined = refine(epoch, x);
  report.refine_ms = ms_since(t0);
  t0 = Clock::now();
  const Georeference& g = *georeference_;
  // Optionally E_R_G is a yaw about the filter's *current* gravity instead of the tilt of the
  // alignment (see GnssFusionOptions::follow_gravity).
  if (options_.follow_gravity) {
    G_to_ecef_ = gnss::local_to_ecef(g.alignment.rotation_for_gravity(x.gravity),
                                     g.alignment.E_p_G, *enu_);
  }
  AntennaGeometry geometry{G_to_ecef_, g.alignment.lever_arm, gyro, std::nullopt};
  if (options_.follow_gravity && options_.observe_gravity_tilt) {
    geometry.ecef_R_level = enu_->rotation_from_ecef().transpose() * g.alignment.heading_rotation();
  }
  const gnss::AntennaKinematics antenna = antenna_in_ecef(x, geometry);
  // The anchor's antenna through the map in use now: TDCP compares two antenna positions of
  // the state, so both must go through the same G -> ECEF. Through the previous epoch's map,
  // a re-tilt (follow_gravity, every epoch) read as a displacement of tilt times the distance
  // from G's origin: centimetres per epoch hundreds of metres out.
  anchor_.antenna_ecef = G_to_ecef_.rotation * anchor_antenna_G_ + G_to_ecef_.translation;

  // RAIM screening from the predicted antenna position (paper: "GNSS Internal Integrity").
  const gnss::SppSolution spp = gnss::solve_spp(epoch, nav, options_.spp, antenna.position);
  if (keeps_velocities() && spp.valid() && spp.has_velocity) {
    gnss_velocities_.push_back({epoch.t, enu_->rotation_from_ecef() * spp.velocity_ecef});
    while (diff_seconds(epoch.t, gnss_velocities_.front().t) > options_.time_window_s) {
      gnss_velocities_.pop_front();
    }
  }
  const gnss::SlipReport slips = slips_.update(epoch);
  const bool fresh_drift = !std::any_of(clock_initialized_.begin(), clock_initialized_.end(),
                                        [](bool b) { return b; });
  initialize_clocks(spp, x, P);
  if (fresh_drift && spp.has_velocity) {
    P.row(idx::drift).setZero();
    P.col(idx::drift).setZero();
    decorrelate_anchor(idx::drift);
    P(idx::drift, idx::drift) = 0.5 * 0.5;
    x.clock_drift_mps = spp.clock_drift_mps;
  }
  for (int k = 0; k < kNumClockSystems; ++k) {
    if (spp.clock_estimated[static_cast<size_t>(k)]) clock_initialized_[static_cast<size_t>(k)] = true;
  }

  // Mode.
  FusionMode mode = FusionMode::B;
  if (options_.rejection == Rejection::chi2 ||
      (options_.rejection == Rejection::dual && lambda_min >= mode_threshold_)) {
    mode = FusionMode::A;
  }
  if (mode == FusionMode::A && rejecting_epochs_ >= options_.max_rejecting_epochs) {
    mode = FusionMode::B;
    report.mode_forced_b = true;
  }
  report.mode = mode;

  const double dt_code =
      last_code_update_ ? std::max(1e-3, diff_seconds(x.t, *last_code_update_)) : 1.0;
  const double code_scale =
      std::max(1.0, options_.bootstrap_filter.code_correlation_time_s / dt_code);
  const double dt_anchor = last_update_ ? diff_seconds(x.t, *last_update_) : 0.0;
  const bool anchor_usable = last_update_ && dt_anchor > 0.0 &&
                             anchor_time_offset_s_ == offset_of_x &&
                             dt_anchor <= options_.bootstrap_filter.cycle_slip.doppler_max_interval_s;
  const rtk::KlobucharParameters klobuchar = rtk::klobuchar_parameters(nav);
  auto& counts = report.counts;
  auto count = [&](MeasurementType type, Outcome outcome) { counts[type_index(type)].add(outcome); };

  std::vector<GnssRow> rows;
  std::map<SatelliteId, AnchorSatellite> next_anchor;
  for (const gnss::SppSatellite& s : spp.satellites) {
    const bool raim_excluded = s.exclusion == gnss::Exclusion::raim;
    if (s.exclusion != gnss::Exclusion::none && !raim_excluded &&
        s.exclusion != gnss::Exclusion::low_elevation) {
      const bool masked = s.exclusion == gnss::Exclusion::low_cn0 ||
                          s.exclusion == gnss::Exclusion::unhealthy;
      count(MeasurementType::pseudorange, masked ? Outcome::masked : Outcome::unavailable);
      continue;
    }
    const GnssObservation* primary = nullptr;
    for (const GnssObservation& o : epoch.observations) {
      if (o.sat == s.sat && o.code == s.code.code) primary = &o;
    }
    const std::optional<ClockSystem> clock = clock_system_of(s.sat.system);
    if (!primary || !clock || !clock_initialized_[static_cast<size_t>(*clock)]) {
      count(MeasurementType::pseudorange, Outcome::unavailable);
      continue;
    }
    // SPP computed it for the same signal (the screening just ran on this epoch).
    const auto satellite =
        s.satellite ? s.satellite
                    : gnss::satellite_at_transmission(nav, s.sat, epoch.t, primary->pseudorange_m, 1);
    if (!satellite) {
      count(MeasurementType::pseudorange, Outcome::unavailable);
      continue;
    }
    const rtk::AzEl look = rtk::azimuth_elevation(antenna.position, satellite->state.position_ecef);
    if (gnss::apply_mask(options_.spp.mask, s.code.cn0_dbhz, look.elevation_rad) !=
        gnss::MaskResult::pass) {
      count(MeasurementType::pseudorange, Outcome::masked);
      continue;
    }
    ++report.satellites;
    next_anchor[s.sat] = AnchorSatellite{*primary, *satellite};
    if (raim_excluded) {
      count(MeasurementType::pseudorange, Outcome::raim);
      count(MeasurementType::doppler, Outcome::raim);
      count(MeasurementType::tdcp, Outcome::raim);
      continue;
    }
    const gnss::AtmosphereDelays atmosphere = gnss::atmosphere_delays(
        klobuchar, epoch.t, antenna.position, look, options_.spp.atmosphere);
    if (options_.use_pseudorange) {
      if (auto term = gnss::pseudorange_term(options_.spp, s.code, *satellite, look.elevation_rad,
                                             atmosphere)) {
        GnssRow row;
        row.type = RowType::pseudorange;
        row.sat = s.sat;
        row.pseudorange = *term;
        row.variance_scale = code_scale;
        rows.push_back(row);
      }
    }
    if (options_.use_doppler && std::isfinite(primary->doppler_hz)) {
      const bool doppler_raim = spp.has_velocity && s.exclusion == gnss::Exclusion::none &&
                                !s.doppler_used;
      const double variance = gnss::measurement_variance(
          options_.spp.noise, gnss::Observable::doppler, s.sat.system, look.elevation_rad,
          primary->cn0_dbhz);
      if (doppler_raim) {
        count(MeasurementType::doppler, Outcome::raim);
      } else if (auto term = gnss::make_doppler_term(
                     *primary, *satellite, variance,
                     options_.doppler_iono_free
                         ? gnss::second_signal(epoch, *primary, second_signals_, options_.spp)
                         : nullptr)) {
        GnssRow row;
        row.type = RowType::doppler;
        row.sat = s.sat;
        row.doppler = *term;
        rows.push_back(row);
      }
    }
    if (options_.use_tdcp && std::isfinite(primary->carrier_phase_cycles)) {
      const auto a = anchor_satellites_.find(s.sat);
      if (!anchor_usable || a == anchor_satellites_.end() ||
          !slips.is_continuous(s.sat, primary->code)) {
        count(MeasurementType::tdcp, Outcome::slip);
      } else {
        const double rate = options_.bootstrap_filter.tdcp_rate_sigma_mps * dt_anchor;
        const double variance =
            2.0 * gnss::measurement_variance(options_.spp.noise, gnss::Observable::phase,
                                             s.sat.system, look.elevation_rad, primary->cn0_dbhz) +
            rate * rate;
        if (auto term = gnss::make_tdcp_term(a->second.observation, a->second.satellite, *primary,
                                             *satellite, variance)) {
          GnssRow row;
          row.type = RowType::tdcp;
          row.sat = s.sat;
          row.tdcp = *term;
          rows.push_back(row);
        }
      }
    }
  }

  // Prior innovations: clock re-seeding (then the rows again: TDCP depends on the clock too)
  // and the gate.
  std::vector<RowLinearization> prior = linearize_rows(rows, x, geometry);
  if (reseed_clocks(rows, prior, x, P, report)) prior = linearize_rows(rows, x, geometry);
  std::vector<GnssRow> accepted = gate_rows(rows, prior, P, mode, report);

  const bool has_code = std::any_of(accepted.begin(), accepted.end(), [](const GnssRow& r) {
    return r.type == RowType::pseudorange;
  });
  if (!accepted.empty()) {
    const esikf::State before = x;
    const esikf::Covariance before_cov = P;
    esikf::ConsiderBlock* block = tdcp_anchor_block();
    GnssUpdateModel model(std::move(accepted), geometry, anchor_, anchor_antenna_G_, block);
    const esikf::UpdateResult u = esikf::iterated_update(x, P, model, update_options, block);
    if (!esikf::is_valid(x) || !P.allFinite()) {
      x = before;
      P = before_cov;
      report.note = "GNSS update produced an invalid state; kept the prior";
    } else {
      report.applied = u.applied;
    }
  }
  if (has_code && report.applied) last_code_update_ = x.t;
  // The refinement takes the GNSS-only position of an epoch only when nothing of it had to be
  // excluded here: the GNSS-only filter smooths NLOS into metres of bias rather than
  // rejecting it, and the alignment would carry that bias into the whole run.
  if (pending_sample_) {
    const auto& pr = counts[type_index(MeasurementType::pseudorange)];
    if (pr.raim + pr.gate == 0 && pr.used >= 4) refine_samples_.push_back(*pending_sample_);
    pending_sample_.reset();
  }
  // The posterior becomes the next epoch's TDCP anchor (its ECEF position is taken through
  // that epoch's map, above).
  anchor_antenna_G_ = x.p + x.R * geometry.lever_arm;
  anchor_.clock_bias_m = x.clock_bias_m;
  if (options_.tdcp_anchor_uncertainty) anchor_block_ = anchor_block(x, P, geometry);
  anchor_satellites_ = std::move(next_anchor);
  last_update_ = x.t;
  anchor_time_offset_s_ = offset_of_x;
  report.antenna_enu = to_enu(anchor_antenna_G_);
  report.update_ms = ms_since(t0);
  return report;
}

}  // namespace livgo::fusion
