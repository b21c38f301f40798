// `livgo map --config F --bag B [--obs F --nav F ...] -o OUT`: a trajectory and a point map
// from a log; with gnss.enable, georeferenced by the tightly coupled GNSS fusion.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"
#include "pipeline/map_pipeline.hpp"

namespace livgo::cli {

namespace {
struct MapArgs {
  ConfigArgs config;
  std::string bag;
  std::vector<std::string> obs, nav, ubx;
  std::string output;
  double duration = 0.0;
  bool force = false;
};
}  // namespace

void register_map_command(CLI::App& app) {
  auto args = std::make_shared<MapArgs>();
  auto* cmd = app.add_subcommand("map", "Build a trajectory and a point map from a log");
  args->config.add_to(*cmd);
  cmd->add_option("--bag", args->bag, "ROS1 bag with the IMU and LiDAR topics of rig.topics")
      ->required();
  cmd->add_option("--obs", args->obs,
                  "RINEX observation file(s) of the GNSS receiver (instead of the bag's topic)");
  cmd->add_option("--nav", args->nav,
                  "RINEX navigation file(s) (instead of the bag's broadcast ephemerides)");
  cmd->add_option("--ubx", args->ubx,
                  "raw u-blox log(s), RXM-RAWX + RXM-SFRBX (instead of the bag's GNSS topic)");
  cmd->add_option("-o,--output", args->output,
                  "output folder (created; must not exist unless --force)")
      ->required();
  cmd->add_option("--duration", args->duration, "process only the first SECONDS of the log");
  cmd->add_flag("--force", args->force, "replace an existing output folder");
  cmd->callback([args] {
    ProgramOptions options = load_program_options(args->config.config_file, args->config.overrides);
    pipeline::MapRequest request;
    request.bag_path = args->bag;
    request.obs_paths = args->obs;
    request.nav_paths = args->nav;
    request.ubx_paths = args->ubx;
    request.output_dir = args->output;
    request.replace_existing = args->force;
    if (args->duration > 0) request.max_duration_s = args->duration;
    request.config_yaml = to_yaml(options);
    int last_decile = -1;
    Progress progress([&](double f, std::string_view stage) {
      const int decile = static_cast<int>(f * 10);
      if (decile != last_decile) spdlog::info("{:3d}% {}", decile * 10, stage);
      last_decile = decile;
    });
    CancelToken cancel;
    const auto s = pipeline::run_map(request, options.map, progress, cancel);
    std::printf("%s: %zu frames (%zu ok, %zu IMU only, %zu skipped) over %.1f s of log, "
                "path %.1f m, %zu map points; frame median %.2f ms, p95 %.2f ms; %.1f s wall\n",
                s.output_dir.c_str(), s.frames, s.frames_ok, s.frames_imu_only, s.frames_skipped,
                s.log_seconds, s.path_length_m, s.map_points, s.frame_timing.median_ms,
                s.frame_timing.p95_ms, s.wall_seconds);
    if (!s.gnss_status.empty()) {
      std::printf("GNSS: %s; %zu epochs fused, %zu mode switches\n", s.gnss_status.c_str(),
                  s.gnss_epochs_fused, s.mode_switches);
    }
  });
}

}  // namespace livgo::cli
