#include "server/job_runner.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/logging.hpp"

namespace fs = std::filesystem;

namespace livgo::server {

JobRunner::JobRunner(std::string data_dir, ConfigLoader load_config, const PresetCatalog& presets)
    : data_dir_(std::move(data_dir)), load_config_(std::move(load_config)), presets_(presets) {}

namespace {

nlohmann::json summary_json(const pipeline::MapSummary& s) {
  return {{"frames", s.frames},
          {"frames_ok", s.frames_ok},
          {"frames_imu_only", s.frames_imu_only},
          {"frames_skipped", s.frames_skipped},
          {"map_points", s.map_points},
          {"log_seconds", s.log_seconds},
          {"path_length_m", s.path_length_m},
          {"wall_seconds", s.wall_seconds},
          {"frame_median_ms", s.frame_timing.median_ms},
          {"frame_p95_ms", s.frame_timing.p95_ms},
          {"degenerate_fraction", s.degenerate_fraction},
          {"georeferenced", s.georeferenced},
          {"gnss_status", s.gnss_status},
          {"gnss_epochs_fused", s.gnss_epochs_fused},
          {"events", s.events}};
}

}  // namespace

JobOutcome JobRunner::run(const Job& job, const CancelToken& cancel, const ProgressFn& progress) {
  const JobPaths paths(data_dir_, job.id);
  // Users see messages and the log: job folders appear as relative names, nothing else of
  // the server's disk.
  const std::vector<std::string> scrub = paths.server_prefixes();
  JobOutcome outcome;
  std::optional<ThreadLogFile> log;
  try {
    log.emplace(paths.log, scrub, true);  // appended: each run's lines follow the last's
  } catch (const Error&) {
    return {JobState::failed, "cannot write the job log", ""};
  }
  try {
    outcome = run_checked(job, cancel, progress);
  } catch (const Cancelled&) {
    outcome.state = JobState::canceled;
    spdlog::info("job canceled");
  } catch (const std::exception& e) {
    outcome.state = JobState::failed;
    outcome.error = scrub_paths(e.what(), scrub);
    spdlog::error("{}", e.what());
  }
  return outcome;
}

JobOutcome JobRunner::run_checked(const Job& job, const CancelToken& cancel, const ProgressFn& progress) {
  const JobPaths paths(data_dir_, job.id);
  spdlog::info("job {} '{}': run {} of {} input file(s)", job.id, job.name, job.attempts,
               job.request.files.size());
  pipeline::MapRequest request;
  std::vector<std::string> unknown;
  for (const auto& f : job.request.files) {
    const std::string path = paths.inputs + "/" + f.name;
    const InputKind kind = detect_input_kind(path);
    spdlog::info("input {}: {} ({} bytes)", f.name, kind_name(kind), f.size);
    switch (kind) {
      case InputKind::rosbag:
        if (!request.bag_path.empty()) {
          throw Error("more than one ROS1 bag uploaded (" + fs::path(request.bag_path).filename().string() +
                      ", " + f.name + "); a job maps one bag");
        }
        request.bag_path = path;
        break;
      case InputKind::rinex_obs: request.obs_paths.push_back(path); break;
      case InputKind::rinex_nav: request.nav_paths.push_back(path); break;
      case InputKind::ubx: request.ubx_paths.push_back(path); break;
      case InputKind::unknown: unknown.push_back(f.name); break;
    }
  }
  if (!unknown.empty()) {
    std::string names;
    for (const auto& n : unknown) names += (names.empty() ? "" : ", ") + n;
    throw Error(names + ": not a ROS1 bag (#ROSBAG V2.0), RINEX observation/navigation or UBX file");
  }
  if (request.bag_path.empty()) {
    throw Error("no ROS1 bag among the uploaded files: a job needs the bag with the LiDAR and IMU topics");
  }

  std::string config_file;
  std::vector<std::string> overrides;
  if (job.request.has_config) config_file = paths.config;
  if (!job.request.preset.empty()) {
    const auto preset = presets_.find(job.request.preset);
    if (!preset) throw Error("unknown preset '" + job.request.preset + "'");
    if (preset->partial) {
      overrides = flatten_yaml(preset->path);
    } else {
      config_file = preset->path;
    }
  }
  overrides.insert(overrides.end(), job.request.overrides.begin(), job.request.overrides.end());
  LoadedConfig config = load_config_(config_file, overrides);
  if (!config.options.estimator.gnss.enable &&
      (!request.obs_paths.empty() || !request.ubx_paths.empty())) {
    spdlog::warn("GNSS files were uploaded but gnss.enable is false: they are not used "
                 "(set gnss.enable=true to georeference)");
  }
  request.output_dir = paths.output;
  request.replace_existing = true;  // a rerun replaces an interrupted or earlier result
  request.config_yaml = config.yaml;
  request.hidden_path_prefixes = paths.server_prefixes();

  Progress pipeline_progress([&](double fraction, std::string_view stage) {
    progress(std::min(99.0, 99.0 * fraction), std::string(stage));
  });
  const auto summary = pipeline::run_map(request, config.options, pipeline_progress, cancel);
  cancel.throw_if_cancelled();
  progress(99.0, "archive");
  write_zip(paths.output, paths.zip);
  spdlog::info("job {} completed: {} frames, {} map points, {:.1f} s", job.id, summary.frames,
               summary.map_points, summary.wall_seconds);
  return {JobState::completed, "", summary_json(summary).dump()};
}

}  // namespace livgo::server
