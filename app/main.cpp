// livgo: georeferenced LiDAR-inertial-visual-GNSS mapping. This file only wires commands and
// turns errors into exit codes: usage errors exit 2 with the usage line, runtime errors exit 1
// with one line naming what is at fault. Nothing reaches the user as a stack trace.
#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/logging.hpp"

#ifndef LIVGO_VERSION
#define LIVGO_VERSION "unknown"
#endif

namespace {

constexpr const char* kUsage = "usage: livgo [--log-level LEVEL] <command> [options]";

int usage_error(CLI::App& app, const CLI::ParseError& e) {
  std::cerr << "livgo: " << e.what() << "\n";
  // Point at the subcommand the user was typing, so the usage line is the relevant one.
  std::string path;
  for (const CLI::App* sub = &app;;) {
    const auto chosen = sub->get_subcommands();
    if (chosen.empty()) break;
    sub = chosen.front();
    path += " " + sub->get_name();
  }
  if (path.empty()) {
    std::cerr << kUsage << "\n";
  } else {
    std::cerr << "usage: livgo" << path << " [options]   (see: livgo" << path << " --help)\n";
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"livgo: georeferenced maps and trajectories from LiDAR + IMU + camera + raw GNSS "
               "logs (FAST-LIVGO estimator)",
               "livgo"};
  app.set_version_flag("--version", std::string("livgo ") + LIVGO_VERSION);
  app.require_subcommand(1);
  app.fallthrough();

  livgo::cli::GlobalOptions global;
  app.add_option("--log-level", global.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  // Logging is configured before any command callback runs.
  app.parse_complete_callback([&global] {
    livgo::setup_logging(livgo::parse_log_level(global.log_level));
  });

  livgo::cli::register_config_command(app);
  livgo::cli::register_time_command(app);
  livgo::cli::register_gnss_summary_command(app);
  livgo::cli::register_gnss_solve_command(app);
  livgo::cli::register_inspect_command(app);
  livgo::cli::register_simulate_command(app);
  livgo::cli::register_map_command(app);
  livgo::cli::register_lidar_command(app);
  livgo::cli::register_eval_command(app);
  livgo::cli::register_eval_suite_command(app);
  livgo::cli::register_serve_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e);
  } catch (const livgo::Error& e) {
    std::cerr << "livgo: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "livgo: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
