#pragma once
// `livgo map` as a library call: a bag (and later RINEX/UBX) through ingest, the estimator and
// the map accumulator into an output folder that appears only when complete. Progress and
// cancel from the start; nothing printed, diagnostics through the logger. The service's
// workers call the same function.
//
// Output folder:
//   trajectory_local.tum  IMU pose in the G frame per LiDAR frame, LIVO (recorder) GPS seconds
//   trajectory_enu.tum    with GNSS, once georeferenced: IMU pose in ENU, GPS time (the
//                         estimated offset removed), `# livgo enu origin: LAT LON H` first;
//                         the whole run, the part before the georeference re-expressed
//   trajectory.kml, trajectory.geojson   the same track in WGS84
//   georef.json           ENU origin, E_T_G, lever arm, time offset, their uncertainties
//   gnss.csv              per GNSS epoch after the georeference: mode, lambda_min, counts
//   map.ply               undistorted points (ENU when georeferenced, else G), voxel-thinned
//   frames.csv            per frame: time, status, degeneracy, point counts, timings
//   stats.json            summary: frames by status, timings, drops, events, sources, GNSS
//   livgo.yaml            the effective configuration of the run
//   run.log               the run's log lines
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/progress.hpp"
#include "estimator/estimator.hpp"
#include "estimator/fusion/bootstrap_smoother.hpp"
#include "ingest/merged_stream.hpp"

namespace livgo::pipeline {

// YAML section `map_output`.
struct MapOutputOptions {
  double voxel_m = 0.1;          // map.ply keeps one point per voxel of this edge (0: all points)
  long long max_points = 50000000;  // cap on map.ply points (memory bound on long logs)
  // The span before the georeference follows the bootstrap's GNSS positions where the
  // odometry's own uncertainty grew (fusion/bootstrap_smoother.hpp); false: E_T_G alone.
  bool smooth_bootstrap = true;
  fusion::SpanSmootherOptions bootstrap_span;  // how the span reads the GNSS-only positions
  void bind(ConfigSection& s);
};

struct MapOptions {
  EstimatorOptions estimator;
  ingest::MergedStreamOptions stream;
  MapOutputOptions output;

  template <class Visitor>
  void for_each_section(Visitor&& visit) {
    estimator.for_each_section(visit);
    visit("stream", stream);
    visit("map_output", output);
  }
};

// A configuration file (livgo.yaml, a preset) with `--set` style overrides applied, every
// section read and unknown ones rejected; the `log` section, which the program owns, is
// accepted and ignored. Throws livgo::Error naming file, line and key.
MapOptions load_map_options(const std::string& path,
                            const std::vector<std::string>& overrides = {});

struct MapRequest {
  std::string bag_path;
  // RINEX observation and navigation files; with observation files the bag's GNSS topics are
  // not read. Navigation files replace the bag's broadcast ephemerides.
  std::vector<std::string> obs_paths;
  std::vector<std::string> nav_paths;
  // Raw u-blox logs (RXM-RAWX + RXM-SFRBX): observations and the ephemerides they carry; like
  // RINEX observation files they replace the bag's GNSS topics.
  std::vector<std::string> ubx_paths;
  std::string output_dir;
  bool replace_existing = false;
  std::optional<double> max_duration_s;  // process only this much log time
  // Start this far into the log: IMU, LiDAR and GNSS epochs before it are dropped (ephemerides
  // and ionosphere parameters are still read), so the estimator starts on whatever the
  // platform is doing then (a moving start). max_duration_s counts from the log's start.
  std::optional<double> skip_s;
  std::string config_yaml;               // echoed into the output as livgo.yaml
  // A cancel ends the run early but still writes what was mapped up to then (stats.json says
  // "interrupted"): Ctrl-C in the CLI. Off for the server, where a canceled job has no products.
  bool keep_partial_on_cancel = false;
  // Called after each LiDAR frame with the number of frames so far (progress displays).
  std::function<void(size_t frames)> on_frame;
  // Cut out of run.log and stats.json (which name input files): the server's own folders,
  // which its users must not see.
  std::vector<std::string> hidden_path_prefixes;
};

struct TimingSummary {
  double median_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

struct MapSummary {
  std::string output_dir;
  size_t frames = 0, frames_ok = 0, frames_imu_only = 0, frames_skipped = 0;
  size_t map_points = 0;
  double log_seconds = 0.0;
  double path_length_m = 0.0;
  double wall_seconds = 0.0;
  TimingSummary frame_timing;  // FrameTimings::total_ms over processed frames
  double degenerate_fraction = 0.0;
  std::vector<std::string> events;
  // GNSS fusion (gnss.enable).
  bool georeferenced = false;
  std::string gnss_status;  // why not georeferenced, or "georeferenced"
  size_t gnss_epochs_fused = 0;
  size_t mode_switches = 0;
  bool interrupted = false;  // cancelled with keep_partial_on_cancel: outputs cover part of the log
};

MapSummary run_map(const MapRequest& request, MapOptions options, Progress& progress,
                   const CancelToken& cancel);

}  // namespace livgo::pipeline
