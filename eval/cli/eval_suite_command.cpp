// `livgo eval suite`: the ablation table (simulate every scenario, run every configuration,
// evaluate, tabulate, plot). A subcommand of `livgo eval`; register it after
// register_eval_command.
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "eval/suite.hpp"

namespace livgo::cli {

namespace {

struct EvalSuiteArgs {
  std::vector<std::string> scenarios{"campus", "urban", "uav", "open"};
  std::vector<std::string> configurations;
  double duration_s = 0.0;  // 0: each preset's own duration
  int seed = 1;
  std::string output;
  std::vector<std::string> overrides;
  bool force = false;
  bool no_plots = false;
};

void run_eval_suite(const EvalSuiteArgs& args) {
  eval::SuiteOptions options;
  options.scenarios = args.scenarios;
  options.configurations = args.configurations;
  if (args.duration_s > 0.0) options.duration_s = args.duration_s;
  options.seed = args.seed;
  options.output_dir = args.output;
  options.replace_existing = args.force;
  options.sim_overrides = args.overrides;
  options.plots = !args.no_plots;
  int last_percent = -1;
  std::string last_stage;
  Progress progress([&](double f, std::string_view stage) {
    const int percent = static_cast<int>(f * 100);
    if (percent / 10 != last_percent / 10 || stage != last_stage) {
      spdlog::info("{:3d}% {}", percent, stage);
    }
    last_percent = percent;
    last_stage = std::string(stage);
  });
  CancelToken cancel;
  const eval::SuiteResult result = eval::run_suite(options, progress, cancel);
  for (const auto& r : result.runs) {
    if (r.status == eval::RunStatus::failed) {
      spdlog::warn("{} on {} failed: {}", r.configuration, r.scenario, r.note);
    }
  }
  std::ifstream table(result.table_md);
  std::cout << table.rdbuf();
  std::printf("\nwrote %s and %s in %.1f s\n", result.table_md.c_str(),
              result.table_json.c_str(), result.wall_s);
}

}  // namespace

void register_eval_suite_command(CLI::App& app) {
  CLI::App* eval_cmd = nullptr;
  try {
    eval_cmd = app.get_subcommand("eval");
  } catch (const CLI::OptionNotFound&) {
    eval_cmd = app.add_subcommand("eval", "Trajectory evaluation");
  }
  auto args = std::make_shared<EvalSuiteArgs>();
  auto* cmd = eval_cmd->add_subcommand(
      "suite",
      "Ablation table: simulate each scenario, run each configuration, evaluate against the "
      "ground truth (table.md, table.json, plots)");
  std::string scenario_names;
  for (const auto& s : eval::suite_scenarios())
    scenario_names += (scenario_names.empty() ? "" : ",") + s;
  std::string config_names;
  for (const auto& c : eval::suite_configurations())
    config_names += (config_names.empty() ? "" : ",") + c.name;
  cmd->add_option("--scenarios", args->scenarios, "comma-separated, from " + scenario_names)
      ->delimiter(',')
      ->check(CLI::IsMember(eval::suite_scenarios()))
      ->capture_default_str();
  cmd->add_option("--configs", args->configurations,
                  "comma-separated configurations (default: all of " + config_names + ")")
      ->delimiter(',');
  cmd->add_option("--duration", args->duration_s,
                  "seconds to simulate per scenario (default: each scenario's own)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "random seed of every simulation")->capture_default_str();
  cmd->add_option("-o,--output", args->output,
                  "output folder (created; must be empty unless --force)")
      ->required();
  cmd->add_option("--set", args->overrides,
                  "simulator override for every scenario: section.key=value (repeatable)")
      ->type_name("KEY=VALUE");
  cmd->add_flag("--force", args->force, "reuse a non-empty output folder");
  cmd->add_flag("--no-plots", args->no_plots, "skip trajectory.png / error.png");
  cmd->callback([args] { run_eval_suite(*args); });
}

}  // namespace livgo::cli
