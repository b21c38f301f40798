#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/rtklib/rtklib_adapter.hpp"
#include "eval/suite_runs.hpp"
#include "estimator/gnss/gnss_solver.hpp"
#include "pipeline/map_pipeline.hpp"

namespace livgo::eval {

namespace fs = std::filesystem;

namespace {

struct FrameRow {
  double t_s = 0.0;  // scenario seconds (GPS time of the truth)
  bool ok = false;
  bool degenerate = false;
  double total_ms = 0.0;
};

// frames.csv of livgo map (see pipeline/map_pipeline.hpp).
std::vector<FrameRow> read_frames(const fs::path& path, double shift_s, double start_gpst_s) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot read");
  std::string line;
  std::getline(in, line);  // header
  std::vector<FrameRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string field;
    while (f.size() < 17 && std::getline(s, field, ',')) f.push_back(field);
    if (f.size() < 17) throw InputError(path.string(), "short row: " + line);
    FrameRow r;
    r.t_s = std::stod(f[0]) + shift_s - start_gpst_s;
    r.ok = f[1] == "ok";
    r.degenerate = f[9] == "1";
    r.total_ms = std::stod(f[16]);
    rows.push_back(r);
  }
  return rows;
}

// `livgo map` on the simulated log into WORK/map, with the log's livgo.yaml adjusted by `adjust`.
template <class Adjust>
pipeline::MapSummary map_log(const RunContext& ctx, Adjust&& adjust) {
  const fs::path log(ctx.log_dir);
  pipeline::MapOptions options = pipeline::load_map_options((log / "livgo.yaml").string());
  options.estimator.visual.enable = false;
  adjust(options);
  pipeline::MapRequest request;
  request.bag_path = (log / "log.bag").string();
  request.output_dir = (fs::path(ctx.work_dir) / "map").string();
  Progress progress;
  static const CancelToken never;
  return pipeline::run_map(request, options, progress, ctx.cancel ? *ctx.cancel : never);
}

}  // namespace

RunOutput run_lio(const RunContext& ctx) {
  const fs::path log(ctx.log_dir);
  const fs::path work(ctx.work_dir);
  const pipeline::MapSummary summary =
      map_log(ctx, [](pipeline::MapOptions& o) { o.estimator.gnss.enable = false; });

  const LogTruth truth = read_log_truth(log.string());
  RunOutput out;
  out.estimate = read_tum((work / "map" / "trajectory_local.tum").string());
  const double shift = truth.gnss_time_offset_s;
  for (auto& p : out.estimate.poses) p.time = p.time.add_seconds(shift);
  out.local_frame = true;
  out.notes.push_back("LIO only; times moved from the recorder clock to GPS by the true offset " +
                      std::to_string(shift) + " s");

  const std::vector<FrameRow> frames =
      read_frames(work / "map" / "frames.csv", shift, truth.start_gpst_s);
  // Mode timeline (A: LiDAR well constrained, B: degenerate) over the frames with an update.
  for (const auto& f : frames) {
    if (!f.ok) continue;
    const std::string mode = f.degenerate ? "B" : "A";
    if (!out.modes.empty() && out.modes.back().mode == mode) {
      out.modes.back().end_s = f.t_s;
    } else {
      out.modes.push_back({f.t_s, f.t_s, mode});
    }
  }
  auto fraction = [&](auto&& in_set) {
    size_t n = 0, degenerate = 0;
    for (const auto& f : frames) {
      if (!f.ok || !in_set(f.t_s)) continue;
      ++n;
      degenerate += f.degenerate ? 1 : 0;
    }
    return n ? static_cast<double>(degenerate) / n : -1.0;
  };
  out.figures.emplace_back("degenerate_fraction", fraction([](double) { return true; }));
  // Per timeline event of the simulator (scenario.yaml), and for the structured time: moving,
  // not labelled degenerate (corridor, open field) and not under trees.
  for (const char* event : {"lidar_degenerate", "corridor", "tree_cover", "street_canyon"}) {
    const double f = fraction([&](double t) { return truth.during(event, t); });
    if (f >= 0) out.figures.emplace_back(std::string("degenerate_fraction_") + event, f);
  }
  const double structured = fraction([&](double t) {
    return !truth.during("lidar_degenerate", t) && !truth.during("tree_cover", t) &&
           !truth.during("static", t);
  });
  if (structured >= 0) out.figures.emplace_back("degenerate_fraction_structured", structured);
  out.figures.emplace_back("frames", static_cast<double>(summary.frames));
  out.figures.emplace_back("frames_ok", static_cast<double>(summary.frames_ok));
  out.figures.emplace_back("frame_median_ms", summary.frame_timing.median_ms);
  out.figures.emplace_back("frame_p95_ms", summary.frame_timing.p95_ms);
  out.figures.emplace_back("path_length_m", summary.path_length_m);
  out.figures.emplace_back("map_points", static_cast<double>(summary.map_points));
  return out;
}

namespace {

// gnss.csv of livgo map: the Mode A/B timeline in scenario seconds.
std::vector<ModeInterval> read_gnss_modes(const fs::path& path, double start_gpst_s) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot read");
  std::string line;
  std::getline(in, line);  // header
  std::vector<ModeInterval> modes;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string t, t_livo, mode;
    if (!std::getline(s, t, ',') || !std::getline(s, t_livo, ',') || !std::getline(s, mode, ',')) {
      throw InputError(path.string(), "short row: " + line);
    }
    const double t_s = std::stod(t) - start_gpst_s;
    if (!modes.empty() && modes.back().mode == mode) {
      modes.back().end_s = t_s;
    } else {
      modes.push_back({t_s, t_s, mode});
    }
  }
  return modes;
}

}  // namespace

RunOutput run_lio_gnss(const RunContext& ctx, fusion::Rejection rejection) {
  const fs::path log(ctx.log_dir);
  const fs::path work(ctx.work_dir);
  const pipeline::MapSummary summary = map_log(ctx, [&](pipeline::MapOptions& o) {
    o.estimator.gnss.enable = true;
    o.estimator.gnss.rejection = rejection;
  });
  if (!summary.georeferenced) throw Error("livgo map did not georeference: " + summary.gnss_status);

  const LogTruth truth = read_log_truth(log.string());
  RunOutput out;
  out.estimate = read_tum((work / "map" / "trajectory_enu.tum").string());
  out.modes = read_gnss_modes(work / "map" / "gnss.csv", truth.start_gpst_s);
  out.notes.push_back(std::string("LIO + GNSS, rejection ") + fusion::to_string(rejection) +
                      "; GPS time from the run's own DTW offset");
  const auto georef = nlohmann::json::parse(std::ifstream(work / "map" / "georef.json"));
  const double offset = georef["time_offset_s"].get<double>();
  Eigen::Vector3d lever;
  for (int i = 0; i < 3; ++i) lever[i] = georef["lever_arm_m"][static_cast<size_t>(i)].get<double>();
  out.figures.emplace_back("time_offset_s", offset);
  out.figures.emplace_back("time_offset_error_ms", (offset - truth.gnss_time_offset_s) * 1e3);
  out.figures.emplace_back("lever_arm_error_m", (lever - truth.lever_arm).norm());
  out.figures.emplace_back("gnss_epochs_fused", static_cast<double>(summary.gnss_epochs_fused));
  out.figures.emplace_back("mode_switches", static_cast<double>(summary.mode_switches));
  out.figures.emplace_back("frame_median_ms", summary.frame_timing.median_ms);
  out.figures.emplace_back("frame_p95_ms", summary.frame_timing.p95_ms);
  out.figures.emplace_back("wall_s", summary.wall_seconds);
  return out;
}

RunOutput run_gnss_filter(const RunContext& ctx) {
  const fs::path log(ctx.log_dir);
  const rtk::Navigation nav = rtk::read_rinex_nav({(log / "gnss.nav").string()});
  const rtk::ObservationFile obs = rtk::read_rinex_obs((log / "gnss.obs").string(), &nav);
  gnss::GnssSolverOptions options;
  options.mode = gnss::SolveMode::filter;
  const gnss::GnssSolveResult result = gnss::solve_gnss(obs, nav, options, nullptr, ctx.cancel);
  const Trajectory gt = read_tum((log / "groundtruth.tum").string());
  if (!gt.enu_origin) throw InputError((log / "groundtruth.tum").string(), "no ENU origin line");
  const geo::EnuFrame frame(*gt.enu_origin);
  RunOutput out;
  out.estimate.enu_origin = gt.enu_origin;
  for (const auto& s : result.solutions) {
    if (!s.valid) continue;
    StampedPose p;
    p.time = s.t;
    p.position = frame.from_ecef(s.position_ecef);
    p.orientation = Eigen::Quaterniond::Identity();
    out.estimate.poses.push_back(p);
  }
  out.point = EstimatePoint::antenna;
  out.position_only = true;
  out.epochs_expected = result.solutions.size();
  out.notes.push_back(std::string("livgo gnss solve --mode filter (defaults: 15 deg / 35 dB-Hz masks, ") +
                      (result.summary.iono_free ? "iono-free" : "single-frequency") + ")");
  return out;
}

}  // namespace livgo::eval
