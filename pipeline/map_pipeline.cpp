#include "pipeline/map_pipeline.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/staged_folder.hpp"
#include "eval/tum_io.hpp"
#include "ingest/rosbag_source.hpp"
#include "pipeline/map_accumulator.hpp"
#include "pipeline/point_cloud_io.hpp"

namespace livgo::pipeline {

void MapOutputOptions::bind(ConfigSection& s) {
  s.field("voxel_m", voxel_m, "map.ply keeps one point per voxel of this edge, 0: all");
  s.field("max_points", max_points, "cap on map.ply points");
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

// Per-frame rows, written as frames come (the file is in the staging folder until commit).
class FrameTable {
 public:
  explicit FrameTable(const std::string& path) : out_(path) {
    if (!out_) throw Error(path + ": cannot write");
    out_ << "t_gpst_s,status,points_raw,points_used,points_matched,iterations,"
            "lambda_min_position,lambda_min_rotation,smoothed_position,degenerate,"
            "lambda_max_position,"
            "preprocess_ms,propagate_ms,undistort_ms,update_ms,map_ms,total_ms,reason\n";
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
         << ',' << r.timings.total_ms << ",\"" << r.reason << "\"\n";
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
    auto source = std::make_unique<ingest::RosbagSource>(
        request.bag_path, ingest::RosbagSourceOptions::from_rig(options.estimator.rig));
    bag = source.get();
    stream.add(std::move(source));
  }
  const auto span = bag->record_span();
  StagedFolder folder(request.output_dir, request.replace_existing);

  MapSummary summary;
  if (options.estimator.gnss.enable) {
    summary.events.push_back(
        "gnss.enable is set, but GNSS fusion is not in this build yet: running LIO only");
  }
  if (options.estimator.visual.enable) {
    summary.events.push_back(
        "visual.enable is set, but the visual update is not in this build yet: running LIO only");
  }
  for (const auto& e : summary.events) spdlog::warn("{}", e);

  Estimator estimator(options.estimator);
  MapAccumulator map(options.output.voxel_m, static_cast<size_t>(std::max(0LL, options.output.max_points)));
  FrameTable frames(folder.file("frames.csv"));
  eval::Trajectory trajectory;
  std::vector<double> frame_ms;
  size_t degenerate = 0, measured = 0;
  std::optional<Time> first_t, last_t;

  auto drain = [&] {
    FrameResult r;
    while (estimator.pop_result(r)) {
      frames.add(r);
      ++summary.frames;
      switch (r.status) {
        case FrameStatus::ok:
        case FrameStatus::first_frame:
          ++summary.frames_ok;
          map.add(r.points_world, r.intensities);
          break;
        case FrameStatus::imu_only:
          ++summary.frames_imu_only;
          map.add(r.points_world, r.intensities);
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
    }
    for (auto& e : estimator.take_events()) {
      spdlog::info("{}", e);
      summary.events.push_back(std::move(e));
    }
  };

  progress.begin_stage("mapping", 0.0, 0.95);
  size_t count = 0, imu_count = 0, scan_count = 0;
  while (auto msg = stream.next()) {
    if ((++count & 0x3FF) == 0) cancel.throw_if_cancelled();
    if (!first_t) first_t = msg->t;
    if (request.max_duration_s && diff_seconds(msg->t, *first_t) > *request.max_duration_s) break;
    last_t = msg->t;
    if (auto* imu = std::get_if<ImuSample>(&msg->data)) {
      ++imu_count;
      estimator.feed_imu(*imu);
    } else if (auto* scan = std::get_if<LidarScan>(&msg->data)) {
      ++scan_count;
      estimator.feed_lidar(std::move(*scan));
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
  cancel.throw_if_cancelled();
  // Nothing to map: say which input is missing instead of writing empty files.
  const auto& topics = options.estimator.rig.topics;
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
  frames.close(folder.file("frames.csv"));
  eval::write_tum(folder.file("trajectory_local.tum"), trajectory);
  write_ply(folder.file("map.ply"), map.points(), map.intensities());
  if (!request.config_yaml.empty()) {
    std::ofstream yaml(folder.file("livgo.yaml"));
    yaml << request.config_yaml;
  }

  summary.map_points = map.points().size();
  summary.log_seconds = first_t && last_t ? diff_seconds(*last_t, *first_t) : 0.0;
  summary.frame_timing = summarize(frame_ms);
  summary.degenerate_fraction = measured ? static_cast<double>(degenerate) / measured : 0.0;

  nlohmann::json stats;
  stats["input"] = request.bag_path;
  stats["frames"] = {{"total", summary.frames},
                     {"ok", summary.frames_ok},
                     {"imu_only", summary.frames_imu_only},
                     {"skipped", summary.frames_skipped}};
  stats["log_seconds"] = summary.log_seconds;
  stats["path_length_m"] = summary.path_length_m;
  stats["map_points"] = summary.map_points;
  stats["frame_timing"] = timing_json(summary.frame_timing);
  stats["degenerate_fraction"] = summary.degenerate_fraction;
  stats["degeneracy_threshold"] = options.estimator.degeneracy.threshold;
  stats["events"] = summary.events;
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
  if (!trajectory.poses.empty()) {
    const auto& last = trajectory.poses.back();
    stats["final_position_m"] = {last.position.x(), last.position.y(), last.position.z()};
  }
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  stats["wall_seconds"] = summary.wall_seconds;
  {
    std::ofstream out(folder.file("stats.json"));
    out << stats.dump(2) << "\n";
    if (!out) throw Error(folder.file("stats.json") + ": write failed");
  }
  folder.commit();
  summary.output_dir = request.output_dir;
  progress.finish();
  return summary;
}

}  // namespace livgo::pipeline
