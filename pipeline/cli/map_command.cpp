// `livgo map --config F --bag B [--obs F --nav F ...] -o OUT`: a trajectory and a point map
// from a log; with gnss.enable, georeferenced by the tightly coupled GNSS fusion.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"
#include "app/signal_watcher.hpp"
#include "pipeline/map_pipeline.hpp"

namespace livgo::cli {

namespace {
struct MapArgs {
  ConfigArgs config;
  std::string bag;
  std::vector<std::string> obs, nav, ubx;
  std::string output;
  double duration = 0.0;
  double skip = 0.0;
  bool force = false;
};
// Progress on stderr: a bar redrawn in place on a terminal (percent of log time, stage,
// frames/s), a plain line every 10 % otherwise (logs, CI).
class ProgressDisplay {
 public:
  ProgressDisplay() : terminal_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

  void progress(double fraction, std::string_view stage) {
    fraction_ = fraction;
    stage_ = std::string(stage);
    if (terminal_) {
      draw(false);
    } else if (const int decile = static_cast<int>(fraction * 10); decile != last_decile_) {
      last_decile_ = decile;
      spdlog::info("{:3d}% {}, {} frames, {:.1f} frames/s", decile * 10, stage_, frames_, rate());
    }
  }
  void frame(size_t frames) {
    frames_ = frames;
    if (terminal_) draw(false);
  }
  void finish() {
    if (!terminal_ || !drawn_) return;
    draw(true);
    std::fputc('\n', stderr);
  }

 private:
  double rate() const {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return s > 0 ? static_cast<double>(frames_) / s : 0.0;
  }
  void draw(bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    drawn_ = true;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction_ * kWidth);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(kWidth - filled), '.');
    std::fprintf(stderr, "\r[%s] %3d%%  %-16s %6zu frames  %5.1f frames/s ", bar.c_str(),
                 static_cast<int>(fraction_ * 100), stage_.c_str(), frames_, rate());
    std::fflush(stderr);
  }

  bool terminal_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
  double fraction_ = 0.0;
  std::string stage_;
  size_t frames_ = 0;
  int last_decile_ = -1;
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
  cmd->add_option("--skip", args->skip,
                  "start SECONDS into the log (sensor data before dropped; a moving start)")
      ->check(CLI::NonNegativeNumber);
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
    if (args->skip > 0) request.skip_s = args->skip;
    request.config_yaml = to_yaml(options);
    ProgressDisplay display;
    Progress progress([&](double f, std::string_view stage) { display.progress(f, stage); });
    request.on_frame = [&](size_t frames) { display.frame(frames); };
    request.keep_partial_on_cancel = true;
    CancelToken cancel;
    pipeline::MapSummary s;
    try {
      // The first Ctrl-C cancels the run, which then writes what it mapped; a second one ends
      // the process at once.
      SignalWatcher signals([&cancel](int count) {
        if (count > 1) _exit(130);
        spdlog::warn("interrupted: writing what was mapped so far (press Ctrl-C again to abort)");
        cancel.cancel();
      });
      s = pipeline::run_map(request, options.map, progress, cancel);
    } catch (...) {
      display.finish();  // the error line starts on a line of its own
      throw;
    }
    display.finish();
    std::printf("%s: %zu frames (%zu ok, %zu IMU only, %zu skipped) over %.1f s of log, "
                "path %.1f m, %zu map points; frame median %.2f ms, p95 %.2f ms; %.1f s wall\n",
                s.output_dir.c_str(), s.frames, s.frames_ok, s.frames_imu_only, s.frames_skipped,
                s.log_seconds, s.path_length_m, s.map_points, s.frame_timing.median_ms,
                s.frame_timing.p95_ms, s.wall_seconds);
    if (!s.gnss_status.empty()) {
      std::printf("GNSS: %s; %zu epochs fused, %zu mode switches\n", s.gnss_status.c_str(),
                  s.gnss_epochs_fused, s.mode_switches);
    }
    if (s.interrupted) {
      std::printf("interrupted: the outputs cover the first %.1f s of the log\n", s.log_seconds);
      std::fflush(stdout);
      std::exit(130);  // outputs are complete and committed; the caller learns it was cut short
    }
  });
}

}  // namespace livgo::cli
