// `livgo simulate`: generate a sample log (bag + RINEX + ground truth) from a built-in scenario
// or a scenario file.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "sim/simulation.hpp"

namespace livgo::cli {

namespace {

struct SimulateArgs {
  std::string scenario;
  std::string config_file;
  std::vector<std::string> overrides;
  std::string output;
  double duration = 0.0;
  int seed = -1;
  bool force = false;
  bool print_config = false;
};

}  // namespace

void register_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* cmd = app.add_subcommand(
      "simulate", "Write a simulated LiDAR-inertial-visual-GNSS log with ground truth");
  std::string names;
  for (const auto& n : sim::preset_names()) names += (names.empty() ? "" : ", ") + n;
  auto* scenario = cmd->add_option("-s,--scenario", args->scenario, "built-in scenario: " + names)
                       ->check(CLI::IsMember(sim::preset_names()));
  auto* config = cmd->add_option("-c,--config", args->config_file,
                                 "scenario file (a copy of config/sim/*.yaml or a scenario.yaml)");
  scenario->excludes(config);
  cmd->add_option("--set", args->overrides, "override: section.key=value (repeatable)")
      ->type_name("KEY=VALUE");
  cmd->add_option("--duration", args->duration, "seconds to simulate (default: the scenario's)");
  cmd->add_option("--seed", args->seed, "random seed (default: the scenario's)");
  cmd->add_option("-o,--output", args->output, "output folder (created; must not exist unless --force)");
  cmd->add_flag("--force", args->force, "replace an existing output folder");
  cmd->add_flag("--print-config", args->print_config,
                "print the effective scenario configuration and exit");
  cmd->callback([args] {
    if (args->scenario.empty() && args->config_file.empty())
      throw CLI::ValidationError("simulate", "give --scenario NAME or --config FILE");
    if (args->output.empty() && !args->print_config)
      throw CLI::ValidationError("simulate", "give the output folder with -o DIR");
    std::vector<std::string> overrides = args->overrides;
    if (args->duration > 0) overrides.push_back("scenario.duration_s=" + std::to_string(args->duration));
    if (args->seed >= 0) overrides.push_back("scenario.seed=" + std::to_string(args->seed));
    sim::SimulationOptions options =
        sim::load_simulation_options(args->scenario, args->config_file, overrides);
    if (args->print_config) {
      ConfigWriter writer;
      options.for_each_section([&](const char* name, auto& s) { writer.add(name, s); });
      std::cout << writer.yaml();
      return;
    }
    int last_percent = -1;
    Progress progress([&](double f, std::string_view stage) {
      const int percent = static_cast<int>(f * 100);
      if (percent / 10 != last_percent / 10) spdlog::info("{:3d}% {}", percent, stage);
      last_percent = percent;
    });
    CancelToken cancel;
    const auto summary = sim::simulate(options, args->output, args->force, progress, cancel);
    std::printf("%s: %zu IMU samples, %zu LiDAR scans (%zu points), %zu images, %zu GNSS epochs "
                "in %.1f s\n",
                summary.output_dir.c_str(), summary.imu_samples, summary.lidar_scans,
                summary.lidar_points, summary.images, summary.gnss_epochs, summary.wall_seconds);
  });
}

}  // namespace livgo::cli
