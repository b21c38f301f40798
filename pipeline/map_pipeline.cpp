#include "pipeline/map_pipeline.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/logging.hpp"
#include "core/staged_folder.hpp"
#include "eval/tum_io.hpp"
#include "core/rtklib/navigation.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/rosbag_source.hpp"
#include "ingest/ubx_source.hpp"
#include "pipeline/batch_ionosphere.hpp"
#include "pipeline/bootstrap_span.hpp"
#include "pipeline/map_accumulator.hpp"
#include "pipeline/point_cloud_io.hpp"
#include "pipeline/run_smoothing.hpp"
#include "pipeline/trajectory_export.hpp"

namespace livgo::pipeline {

void MapOutputOptions::bind(ConfigSection& s) {
  s.field("voxel_m", voxel_m, "map.ply keeps one point per voxel of this edge, 0: all");
  s.field("max_points", max_points, "cap on map.ply points");
  s.field("smooth_bootstrap", smooth_bootstrap,
          "before the georeference, follow the bootstrap's GNSS where the odometry was weak");
  s.field("bootstrap_fix_noise_m", bootstrap_span.fix_noise_m,
          "the bootstrap's GNSS positions' error from epoch to epoch, m");
  s.field("bootstrap_fix_bias_walk_m", bootstrap_span.fix_bias_walk_m_per_sqrt_s,
          "how fast their slow error moves, m/sqrt(s); negative: white at their own sigma");
  s.field("bootstrap_odometry_scale_walk", bootstrap_span.odometry_scale_walk_per_sqrt_m,
          "how fast the odometry's scale error before the georeference moves, 1/sqrt(m), "
          "on frames of weak LiDAR (0: no scale error)");
  s.field("bootstrap_weak_lidar_information", bootstrap_span.weak_lidar_information,
          "those frames: smoothed position lambda_min below this, m^-2");
}

MapOptions load_map_options(const std::string& path, const std::vector<std::string>& overrides) {
  Config config = Config::load_file(path);
  for (const auto& assignment : overrides) config.apply_override(assignment);
  config.ignore_section("log");
  MapOptions options;
  options.for_each_section([&](const char* name, auto& section) { config.read(name, section); });
  config.check_all_sections_read();
  return options;
}

namespace {

TimingSummary summarize(std::vector<double> ms) {
  TimingSummary t;
  if (ms.empty()) return t;
  std::sort(ms.begin(), ms.end());
  t.median_ms = ms[ms.size() / 2];
  t.p95_ms = ms[std::min(ms.size() - 1, static_cast<size_t>(0.95 * ms.size()))];
  t.max_ms = ms.back();
  return t;
}

nlohmann::json timing_json(const TimingSummary& t) {
  return {{"median_ms", t.median_ms}, {"p95_ms", t.p95_ms}, {"max_ms", t.max_ms}};
}

nlohmann::json smoothing_json(const RunSmoothing& s) {
  return {{"poses", s.poses},
          {"map_frames", s.map_frames},
          {"position_change_rms_m", s.position_rms_m},
          {"position_change_max_m", s.position_max_m},
          {"rotation_change_max_deg", s.rotation_max_deg}};
}

// Per-frame rows, written as frames come (the file is in the staging folder until commit).
class FrameTable {
 public:
  explicit FrameTable(const std::string& path) : out_(path) {
    if (!out_) throw Error(path + ": cannot write");
    out_ << "t_gpst_s,status,points_raw,points_used,points_matched,iterations,"
            "lambda_min_position,lambda_min_rotation,smoothed_position,degenerate,"
            "lambda_max_position,"
            "preprocess_ms,propagate_ms,undistort_ms,update_ms,map_ms,total_ms,reason,"
            "gyro_bias_x,gyro_bias_y,gyro_bias_z,accel_bias_x,accel_bias_y,accel_bias_z,"
            "speed_mps,velocity_x,velocity_y,velocity_z,gravity_x,gravity_y,gravity_z,"
            "accel_bias_sigma_x,accel_bias_sigma_y,accel_bias_sigma_z\n";
    out_.setf(std::ios::fixed);
  }
  void add(const FrameResult& r) {
    out_.precision(6);
    out_ << r.t.seconds() << ',' << to_string(r.status) << ',' << r.points_raw << ','
         << r.points_used << ',' << r.points_matched << ',' << r.iterations << ',';
    out_.precision(3);
    out_ << r.degeneracy.lambda_min_position << ',' << r.degeneracy.lambda_min_rotation << ','
         << r.degeneracy.smoothed_position << ',' << (r.degeneracy.degenerate ? 1 : 0) << ','
         << r.degeneracy.lambda_max_position << ','
         << r.timings.preprocess_ms << ',' << r.timings.propagate_ms << ','
         << r.timings.undistort_ms << ',' << r.timings.update_ms << ',' << r.timings.map_ms
         << ',' << r.timings.total_ms << ",\"" << r.reason << "\"";
    out_.precision(6);
    const auto& x = r.state;
    out_ << ',' << x.gyro_bias.x() << ',' << x.gyro_bias.y() << ',' << x.gyro_bias.z() << ','
         << x.accel_bias.x() << ',' << x.accel_bias.y() << ',' << x.accel_bias.z() << ','
         << x.v.norm() << ',' << x.v.x() << ',' << x.v.y() << ',' << x.v.z() << ','
         << x.gravity.x() << ',' << x.gravity.y() << ',' << x.gravity.z();
    // How sure the filter is of its bias: a bias it is wrongly sure of is how a walk drifts.
    const auto bias_var = r.covariance.diagonal().segment<3>(esikf::idx::accel_bias);
    out_ << ',' << std::sqrt(std::max(0.0, bias_var.x())) << ','
         << std::sqrt(std::max(0.0, bias_var.y())) << ',' << std::sqrt(std::max(0.0, bias_var.z()))
         << "\n";
  }
  void close(const std::string& path) {
    out_.close();
    if (!out_) throw Error(path + ": write failed");
  }

 private:
  std::ofstream out_;
};

eval::StampedPose to_pose(const FrameResult& r) {
  eval::StampedPose p;
  p.time = r.t;
  p.position = r.state.p;
  p.orientation = Eigen::Quaterniond(r.state.R).normalized();
  return p;
}


// Per GNSS epoch after the georeference.
class GnssTable {
 public:
  explicit GnssTable(const std::string& path) : out_(path) {
    if (!out_) throw Error(path + ": cannot write");
    out_ << "t_gpst_s,t_livo_s,mode,forced_b,lambda_min,applied,satellites,"
            "pr_used,pr_raim,pr_gate,pr_masked,pr_unavailable,dop_used,dop_raim,dop_gate,"
            "tdcp_used,tdcp_gate,tdcp_slip,east_m,north_m,up_m,refine_ms,update_ms,refined,note\n";
    out_.setf(std::ios::fixed);
  }
  void add(const fusion::GnssEpochReport& r) {
    using gnss::MeasurementType;
    auto c = [&](MeasurementType t) -> const gnss::MeasurementCounts& {
      return r.counts[static_cast<size_t>(t)];
    };
    const auto& pr = c(MeasurementType::pseudorange);
    const auto& dop = c(MeasurementType::doppler);
    const auto& td = c(MeasurementType::tdcp);
    out_.precision(6);
    out_ << r.t_gnss.seconds() << ',' << r.t_livo.seconds() << ',' << fusion::to_string(r.mode)
         << ',' << (r.mode_forced_b ? 1 : 0) << ',';
    out_.precision(1);
    out_ << r.lambda_min << ',' << (r.applied ? 1 : 0) << ',' << r.satellites << ',' << pr.used
         << ',' << pr.raim << ',' << pr.gate << ',' << pr.masked << ',' << pr.unavailable << ','
         << dop.used << ',' << dop.raim << ',' << dop.gate << ',' << td.used << ',' << td.gate
         << ',' << td.slip << ',';
    out_.precision(3);
    out_ << r.antenna_enu.x() << ',' << r.antenna_enu.y() << ',' << r.antenna_enu.z() << ','
         << r.refine_ms << ',' << r.update_ms << ',' << (r.alignment_refined ? 1 : 0) << ",\""
         << r.note << "\"\n";
  }
  void close(const std::string& path) {
    out_.close();
    if (!out_) throw Error(path + ": write failed");
  }

 private:
  std::ofstream out_;
};

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

// The lever arm the Doppler velocities in turns give (reported; the updates use lever_arm_m).
nlohmann::json lever_arm_json(const fusion::LeverArmEstimate& e) {
  const Eigen::Vector3d sigma = e.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  nlohmann::json js = {{"ok", e.ok}, {"samples", e.samples}};
  if (!e.ok) {
    js["reason"] = e.reason.empty() ? "no velocities after the georeference" : e.reason;
    return js;
  }
  js["m"] = {e.lever_arm.x(), e.lever_arm.y(), e.lever_arm.z()};
  js["sigma_m"] = {sigma.x(), sigma.y(), sigma.z()};
  js["residual_rms_mps"] = e.rms_mps;
  js["time_offset_residual_s"] = e.time_offset_residual_s;  // fitted alongside
  js["time_offset_residual_sigma_s"] = e.time_offset_residual_sigma_s;
  return js;
}

nlohmann::json georef_json(const fusion::Georeference& g) {
  const auto& a = g.alignment;
  const Eigen::Matrix<double, 7, 1> sigma = a.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  Eigen::Matrix4d E_T_G = Eigen::Matrix4d::Identity();
  E_T_G.topLeftCorner<3, 3>() = a.E_R_G;
  E_T_G.topRightCorner<3, 1>() = a.E_p_G;
  return {
      {"enu_origin",
       {{"latitude_deg", g.enu_origin.latitude_deg},
        {"longitude_deg", g.enu_origin.longitude_deg},
        {"height_m", g.enu_origin.height_m}}},
      {"E_T_G", matrix_json(E_T_G)},
      {"yaw_deg", a.yaw_rad * 57.29577951308232},
      {"yaw_sigma_deg", sigma[0] * 57.29577951308232},
      {"E_p_G_m", {a.E_p_G.x(), a.E_p_G.y(), a.E_p_G.z()}},
      {"E_p_G_sigma_m", {sigma[1], sigma[2], sigma[3]}},
      {"lever_arm_m", {a.lever_arm.x(), a.lever_arm.y(), a.lever_arm.z()}},
      {"lever_arm_sigma_m", {sigma[4], sigma[5], sigma[6]}},
      {"alignment_rms_m", a.rms_m},
      {"alignment_samples", a.samples},
      {"alignment_outliers", a.outliers},
      {"time_offset_s", g.time_offset_s},
      {"time_offset_dtw_s", g.time_calibration.dtw_offset_s},
      {"time_offset_method", fusion::to_string(g.time_calibration.method)},
      {"time_offset_sigma_s", g.time_calibration.sigma_s},
      {"time_offset_speed_rms_mps", g.time_calibration.rms_mps},
      {"time_offset_samples", g.time_calibration.samples},
      {"initialized_at_livo_gpst_s", g.initialized_at.seconds()},
      {"lever_arm_velocity_fit", lever_arm_json(g.lever_arm_from_velocity)},
  };
}

}  // namespace

MapSummary run_map(const MapRequest& request, MapOptions options, Progress& progress,
                   const CancelToken& cancel) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (request.bag_path.empty()) throw Error("map: no input bag");
  if (request.output_dir.empty()) throw Error("map: no output folder");

  // Open the input first: a bad bag should fail before any output folder appears.
  ingest::RosbagSource* bag = nullptr;
  ingest::MergedStream stream(options.stream);
  {
    auto source_options = ingest::RosbagSourceOptions::from_rig(options.estimator.rig);
    // Nothing uses images until the visual update exists: not decoding them is most of the
    // reading cost of a camera bag.
    if (!options.estimator.visual.enable) source_options.topics.camera.clear();
    auto source = std::make_unique<ingest::RosbagSource>(request.bag_path, source_options);
    bag = source.get();
    stream.add(std::move(source));
  }
  const auto span = bag->record_span();
  const bool use_gnss = options.estimator.gnss.enable;
  // A configured topic the bag does not have: say so before any processing.
  {
    const auto& types = bag->topic_types();
    std::string available;
    for (const auto& [topic, type] : types) available += (available.empty() ? "" : ", ") + topic;
    const auto& topics = options.estimator.rig.topics;
    for (const auto& [role, topic] : {std::pair<const char*, const std::string&>{"lidar", topics.lidar},
                                      {"imu", topics.imu}}) {
      if (!types.count(topic)) {
        throw InputError(request.bag_path, std::string("no topic '") + topic + "' (rig.topics." +
                                               role + "); the bag has: " + available);
      }
    }
    if (use_gnss && request.obs_paths.empty() && request.ubx_paths.empty() &&
        !types.count(topics.gnss_meas)) {
      spdlog::warn("{}: no GNSS topic '{}' (rig.topics.gnss_meas) and no --obs/--ubx file: running as LIO",
                   request.bag_path, topics.gnss_meas);
    }
  }
  std::optional<rtk::Navigation> navigation;
  if (use_gnss && !request.nav_paths.empty()) navigation = rtk::read_rinex_nav(request.nav_paths);
  if (use_gnss) {
    for (const auto& obs : request.obs_paths) {
      stream.add(std::make_unique<ingest::RinexObsSource>(obs, navigation ? &*navigation : nullptr));
    }
    for (const auto& ubx : request.ubx_paths) stream.add(std::make_unique<ingest::UbxSource>(ubx));
  }
  StagedFolder folder(request.output_dir, request.replace_existing);
  const ThreadLogFile run_log(folder.file("run.log"), request.hidden_path_prefixes);

  MapSummary summary;
  if (options.estimator.visual.enable) {
    summary.events.push_back(
        "visual.enable is set, but the visual update is not in this build yet: running LIO only");
  }
  for (const auto& e : summary.events) spdlog::warn("{}", e);

  // Before the navigation goes into the estimator: a first pass over the GNSS for whole-arc
  // ionosphere levels.
  std::optional<BatchIonosphere> batch_ionosphere;
  const auto& levelled = options.estimator.gnss.levelled_ionosphere;
  const bool has_gnss_input = !request.obs_paths.empty() || !request.ubx_paths.empty() ||
                              bag->topic_types().count(options.estimator.rig.topics.gnss_meas) > 0;
  if (use_gnss && levelled.enable && levelled.batch && has_gnss_input) {
    auto bag_options = ingest::RosbagSourceOptions::from_rig(options.estimator.rig);
    batch_ionosphere.emplace(levelled, options.estimator.gnss.spp, request.bag_path, bag_options,
                             request.obs_paths, request.ubx_paths,
                             navigation ? &*navigation : nullptr);
    spdlog::info("ionosphere: {} satellite arcs levelled over their whole length ({} GNSS epochs)",
                 batch_ionosphere->arcs(), batch_ionosphere->epochs_read());
  }
  EstimatorOptions estimator_options = options.estimator;
  // The batch pass levels the epochs; the estimator's own (running) leveller would redo it.
  if (batch_ionosphere) estimator_options.gnss.levelled_ionosphere.enable = false;
  Estimator estimator(estimator_options);
  if (navigation) estimator.set_navigation(std::move(*navigation));
  std::optional<GnssTable> gnss_table;
  if (use_gnss) gnss_table.emplace(folder.file("gnss.csv"));
  nlohmann::json mode_timeline = nlohmann::json::array();
  std::array<gnss::MeasurementCounts, 3> gnss_counts;
  fusion::FusionMode last_mode = fusion::FusionMode::none;
  const bool rinex_gnss = !request.obs_paths.empty() || !request.ubx_paths.empty();
  size_t gnss_epochs_read = 0;
  std::vector<double> gnss_ms, gnss_update_ms;
  MapAccumulator map(options.output.voxel_m, static_cast<size_t>(std::max(0LL, options.output.max_points)));
  FrameTable frames(folder.file("frames.csv"));
  eval::Trajectory trajectory;
  std::vector<PoseConfidence> confidence;  // per trajectory pose
  std::vector<double> frame_ms;
  size_t degenerate = 0, measured = 0;
  std::optional<Time> first_t, last_t;

  auto drain = [&] {
    FrameResult r;
    while (estimator.pop_result(r)) {
      frames.add(r);
      ++summary.frames;
      if (request.on_frame) request.on_frame(summary.frames);
      switch (r.status) {
        case FrameStatus::ok:
        case FrameStatus::first_frame:
          ++summary.frames_ok;
          map.add(r.points_world, r.intensities, r.t.seconds());
          break;
        case FrameStatus::imu_only:
          ++summary.frames_imu_only;
          map.add(r.points_world, r.intensities, r.t.seconds());
          break;
        case FrameStatus::skipped:
          ++summary.frames_skipped;
          break;
      }
      if (r.status == FrameStatus::skipped) continue;
      if (r.status == FrameStatus::ok) {
        frame_ms.push_back(r.timings.total_ms);
        ++measured;
        degenerate += r.degeneracy.degenerate ? 1 : 0;
      }
      if (!r.reason.empty()) spdlog::debug("frame {}: {}: {}", r.t.to_iso_gpst(), to_string(r.status), r.reason);
      const eval::StampedPose pose = to_pose(r);
      if (!trajectory.poses.empty()) {
        if (!(trajectory.poses.back().time < pose.time)) continue;
        summary.path_length_m += (pose.position - trajectory.poses.back().position).norm();
      }
      trajectory.poses.push_back(pose);
      confidence.push_back({r.covariance.block<3, 3>(esikf::idx::pos, esikf::idx::pos),
                            r.degeneracy.smoothed_position});
    }
    fusion::GnssEpochReport g;
    while (estimator.pop_gnss_report(g)) {
      gnss_table->add(g);
      gnss_ms.push_back(g.refine_ms + g.update_ms);
      gnss_update_ms.push_back(g.update_ms);
      ++summary.gnss_epochs_fused;
      for (size_t k = 0; k < gnss_counts.size(); ++k) gnss_counts[k].add(g.counts[k]);
      if (g.mode != last_mode) {
        mode_timeline.push_back({{"t_gpst_s", g.t_gnss.seconds()},
                                 {"mode", fusion::to_string(g.mode)},
                                 {"lambda_min", g.lambda_min},
                                 {"forced", g.mode_forced_b}});
        if (last_mode != fusion::FusionMode::none) {
          ++summary.mode_switches;
          spdlog::debug("GNSS mode {} -> {} at {} (lambda_min {:.0f})", fusion::to_string(last_mode),
                        fusion::to_string(g.mode), g.t_gnss.to_iso_gpst(), g.lambda_min);
        }
        last_mode = g.mode;
      }
    }
    for (auto& e : estimator.take_events()) {
      spdlog::info("{}", e);
      summary.events.push_back(std::move(e));
    }
  };

  progress.begin_stage("mapping", 0.0, 0.95);
  size_t count = 0, imu_count = 0, scan_count = 0;
  while (auto msg = stream.next()) {
    if ((++count & 0x3FF) == 0 && cancel.cancelled()) {
      if (!request.keep_partial_on_cancel) throw Cancelled();
      summary.interrupted = true;
      break;
    }
    if (!first_t) first_t = msg->t;
    if (request.max_duration_s && diff_seconds(msg->t, *first_t) > *request.max_duration_s) break;
    last_t = msg->t;
    const bool skipped = request.skip_s && diff_seconds(msg->t, *first_t) < *request.skip_s;
    if (skipped && (std::holds_alternative<ImuSample>(msg->data) ||
                    std::holds_alternative<LidarScan>(msg->data) ||
                    std::holds_alternative<GnssEpoch>(msg->data))) {
      continue;
    }
    if (auto* imu = std::get_if<ImuSample>(&msg->data)) {
      ++imu_count;
      estimator.feed_imu(*imu);
    } else if (auto* scan = std::get_if<LidarScan>(&msg->data)) {
      ++scan_count;
      estimator.feed_lidar(std::move(*scan));
    } else if (!use_gnss) {
      continue;
    } else if (auto* epoch = std::get_if<GnssEpoch>(&msg->data)) {
      // With RINEX or UBX files the bag's GNSS topic is not used (one receiver).
      if (rinex_gnss && msg->source == 0) continue;  // source 0: the bag
      ++gnss_epochs_read;
      if (batch_ionosphere) batch_ionosphere->annotate(*epoch);
      estimator.feed_gnss(std::move(*epoch));
    } else if (auto* eph = std::get_if<rtk::KeplerEphemeris>(&msg->data)) {
      estimator.feed_ephemeris(*eph);
    } else if (auto* glo = std::get_if<rtk::GlonassEphemeris>(&msg->data)) {
      estimator.feed_glonass_ephemeris(*glo);
    } else if (auto* iono = std::get_if<ingest::IonoParameters>(&msg->data)) {
      estimator.feed_iono(iono->klobuchar);
    } else {
      continue;
    }
    drain();
    if (span && (count & 0xFF) == 0) {
      const double total = diff_seconds(span->second, span->first);
      if (total > 0) progress.report(diff_seconds(msg->t, span->first) / total);
    }
  }
  estimator.finish();
  drain();
  if (cancel.cancelled()) {
    if (!request.keep_partial_on_cancel || trajectory.poses.empty()) throw Cancelled();
    summary.interrupted = true;
  }
  if (summary.interrupted) {
    summary.events.push_back("interrupted (cancel) after " +
                             std::to_string(first_t && last_t ? diff_seconds(*last_t, *first_t) : 0.0) +
                             " s of log: the outputs cover that part");
    spdlog::warn("{}", summary.events.back());
  }
  // Nothing to map: say which input is missing instead of writing empty files.
  const auto& topics = options.estimator.rig.topics;
  const double log_s = first_t && last_t ? diff_seconds(*last_t, *first_t) : 0.0;
  if (request.skip_s && *request.skip_s >= log_s) {
    throw InputError(request.bag_path, fmt::format("--skip {:.1f} s is past the log's end ({:.1f} s of log)",
                                                   *request.skip_s, log_s));
  }
  if (scan_count == 0) {
    throw InputError(request.bag_path, "no LiDAR scan on topic '" + topics.lidar +
                                           "' (rig.topics.lidar; `livgo inspect` lists topics)");
  }
  if (imu_count == 0) {
    throw InputError(request.bag_path, "no IMU sample on topic '" + topics.imu +
                                           "' (rig.topics.imu; `livgo inspect` lists topics)");
  }
  if (trajectory.poses.empty()) {
    throw InputError(request.bag_path, "no LiDAR frame could be used (" +
                                           std::to_string(summary.frames_skipped) +
                                           " skipped; see the log for why)");
  }

  progress.begin_stage("writing outputs", 0.95, 1.0);
  // After the georeference (a LIO run with lio_map_offset: all of it) the outputs are the
  // smoothed run (options.estimator.smoother); the filter's own trajectory is kept beside it.
  const std::vector<esikf::State> smoothed = estimator.smoothed_frames();
  if (!smoothed.empty()) eval::write_tum(folder.file("trajectory_filter.tum"), trajectory);
  const RunSmoothing smoothing = apply_smoothing(smoothed, trajectory, map);
  frames.close(folder.file("frames.csv"));
  eval::write_tum(folder.file("trajectory_local.tum"), trajectory);
  const fusion::GnssFusion* fusion = estimator.gnss();
  const bool georeferenced = fusion && fusion->georeferenced();
  summary.georeferenced = georeferenced;
  if (use_gnss) {
    gnss_table->close(folder.file("gnss.csv"));
    if (georeferenced) {
      summary.gnss_status = "georeferenced";
    } else if (gnss_epochs_read == 0) {
      summary.gnss_status = rinex_gnss ? "the RINEX/UBX files hold no GNSS epoch in the log's span"
                                       : "no GNSS epoch on topic '" +
                                             options.estimator.rig.topics.gnss_meas +
                                             "' and no --obs file: ran as LIO";
    } else {
      summary.gnss_status = "not georeferenced: " + fusion->bootstrap_status();
    }
    if (!georeferenced) spdlog::warn("GNSS: {}", summary.gnss_status);
  }
  nlohmann::json georef_out;
  if (georeferenced) {
    // The whole run in ENU, the part before the georeference included; GPS time.
    const fusion::Georeference& g = *fusion->georeference();
    SpanCorrection bootstrap_span;
    if (options.output.smooth_bootstrap) {
      bootstrap_span = bootstrap_span_correction(g, trajectory, confidence, smoothing.first_change_G,
                                                 options.output.bootstrap_span);
    }
    eval::Trajectory enu;
    enu.enu_origin = g.enu_origin;
    std::vector<GeoTrackPoint> track;
    for (size_t k = 0; k < trajectory.poses.size(); ++k) {
      const auto& p = trajectory.poses[k];
      eval::StampedPose e;
      e.time = p.time.add_seconds(g.time_offset_s);
      e.position = fusion->to_enu(p.position);
      if (k < bootstrap_span.by_pose.size()) e.position += bootstrap_span.by_pose[k];
      e.orientation = Eigen::Quaterniond(fusion->to_enu_rotation(p.orientation.toRotationMatrix())).normalized();
      enu.poses.push_back(e);
      track.push_back({e.time.seconds(), e.position});
    }
    eval::write_tum(folder.file("trajectory_enu.tum"), enu);
    const geo::EnuFrame frame(g.enu_origin);
    write_kml(folder.file("trajectory.kml"), "livgo trajectory", frame, track);
    write_geojson(folder.file("trajectory.geojson"), "livgo trajectory", frame, track);
    {
      std::ofstream out(folder.file("georef.json"));
      georef_out = georef_json(g);
      georef_out["smoother"] = smoothing_json(smoothing);
      georef_out["smoother"]["enabled"] = options.estimator.smoother.enable;
      georef_out["bootstrap_span"] = {{"smoothed", options.output.smooth_bootstrap},
                                      {"frames", bootstrap_span.by_pose.size()},
                                      {"gnss_fixes", bootstrap_span.fixes},
                                      {"correction_rms_m", bootstrap_span.rms_m},
                                      {"correction_max_m", bootstrap_span.max_m}};
      out << georef_out.dump(2) << "\n";
      if (!out) throw Error(folder.file("georef.json") + ": write failed");
    }
    std::vector<Eigen::Vector3f> enu_points;
    enu_points.reserve(map.points().size());
    for (const auto& q : map.points()) {
      enu_points.push_back(fusion->to_enu(q.cast<double>()).cast<float>());
    }
    // The span's frames move with their poses (frames and poses share their times).
    size_t pose = 0;
    for (const auto& f : map.frames()) {
      while (pose < bootstrap_span.by_pose.size() && trajectory.poses[pose].time.seconds() < f.gps_time - 1e-6) ++pose;
      if (pose >= bootstrap_span.by_pose.size()) break;
      if (std::abs(trajectory.poses[pose].time.seconds() - f.gps_time) > 1e-6) continue;
      const Eigen::Vector3f c = bootstrap_span.by_pose[pose].cast<float>();
      for (size_t i = f.first; i < f.end; ++i) enu_points[i] += c;
    }
    // GPS time as in trajectory_enu.tum: the estimated LIVO-to-GNSS offset removed.
    std::vector<double> gps_times = map.times();
    for (auto& t : gps_times) t += g.time_offset_s;
    write_ply(folder.file("map.ply"), enu_points, map.intensities(), gps_times);
  } else {
    write_ply(folder.file("map.ply"), map.points(), map.intensities(), map.times());
  }
  if (!request.config_yaml.empty()) {
    std::ofstream yaml(folder.file("livgo.yaml"));
    yaml << request.config_yaml;
  }

  summary.map_points = map.points().size();
  summary.log_seconds = log_s;
  summary.frame_timing = summarize(frame_ms);
  summary.degenerate_fraction = measured ? static_cast<double>(degenerate) / measured : 0.0;

  nlohmann::json stats;
  stats["input"] = request.bag_path;
  stats["frames"] = {{"total", summary.frames},
                     {"ok", summary.frames_ok},
                     {"imu_only", summary.frames_imu_only},
                     {"skipped", summary.frames_skipped}};
  stats["log_seconds"] = summary.log_seconds;
  stats["interrupted"] = summary.interrupted;
  stats["path_length_m"] = summary.path_length_m;
  stats["map_points"] = summary.map_points;
  stats["frame_timing"] = timing_json(summary.frame_timing);
  stats["degenerate_fraction"] = summary.degenerate_fraction;
  stats["degeneracy_threshold"] = options.estimator.degeneracy.threshold;
  stats["events"] = summary.events;
  if (smoothing.poses > 0 && !georeferenced) {
    // A LIO run smoothed over its weak stretches (lio_map_offset with smoother.enable);
    // trajectory_filter.tum has the filter's own poses.
    stats["smoother"] = smoothing_json(smoothing);
  }
  nlohmann::json drops = nlohmann::json::object();
  for (const auto& [reason, n] : estimator.drops()) drops[reason] = n;
  stats["estimator_drops"] = drops;
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& s : stream.summaries()) {
    nlohmann::json js;
    js["path"] = s.path;
    js["format"] = s.format;
    js["read"] = s.total_read();
    js["delivered"] = s.total_delivered();
    js["dropped"] = s.total_dropped();
    js["notes"] = s.describe();
    js["errors"] = s.errors;
    sources.push_back(js);
  }
  stats["sources"] = sources;
  if (use_gnss) {
    nlohmann::json js;
    js["status"] = summary.gnss_status;
    js["georeferenced"] = georeferenced;
    js["epochs_read"] = gnss_epochs_read;
    js["epochs_fused"] = summary.gnss_epochs_fused;
    js["rejection"] = fusion::to_string(options.estimator.gnss.rejection);
    const char* names[] = {"pseudorange", "doppler", "tdcp"};
    for (size_t k = 0; k < gnss_counts.size(); ++k) {
      const auto& c = gnss_counts[k];
      js["measurements"][names[k]] = {{"used", c.used},   {"raim", c.raim},
                                      {"gate", c.gate},   {"masked", c.masked},
                                      {"slip", c.slip},   {"unavailable", c.unavailable}};
    }
    js["mode_timeline"] = mode_timeline;
    js["mode_switches"] = summary.mode_switches;
    js["bootstrap_epochs"] = fusion ? fusion->bootstrap_epochs() : 0;
    js["init_attempts"] = fusion ? fusion->init_attempts() : 0;
    js["alignment_refinements"] = fusion ? fusion->refinements() : 0;
    nlohmann::json offsets = nlohmann::json::array();
    if (fusion) {
      for (const auto& r : fusion->time_offset_refinements()) {
        offsets.push_back({{"t_livo_gpst_s", r.t.seconds()},
                           {"method", fusion::to_string(r.estimate.method)},
                           {"ok", r.estimate.ok},
                           {"reason", r.estimate.reason},
                           {"estimate_s", r.estimate.offset_s},
                           {"sigma_s", r.estimate.sigma_s},
                           {"misfit_rms_mps", r.estimate.rms_mps},
                           {"samples", r.estimate.samples},
                           {"in_use_s", r.offset_in_use_s}});
      }
    }
    js["time_offset_refinements"] = offsets;
    js["epoch_timing"] = timing_json(summarize(gnss_ms));
    js["update_timing"] = timing_json(summarize(gnss_update_ms));
    if (georeferenced) js["georeference"] = georef_out;
    stats["gnss"] = js;
  }
  if (!trajectory.poses.empty()) {
    const auto& last = trajectory.poses.back();
    stats["final_position_m"] = {last.position.x(), last.position.y(), last.position.z()};
  }
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  stats["wall_seconds"] = summary.wall_seconds;
  {
    std::ofstream out(folder.file("stats.json"));
    out << scrub_paths(stats.dump(2), request.hidden_path_prefixes) << "\n";
    if (!out) throw Error(folder.file("stats.json") + ": write failed");
  }
  folder.commit();
  summary.output_dir = request.output_dir;
  progress.finish();
  return summary;
}

}  // namespace livgo::pipeline
