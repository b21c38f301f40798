// `livgo eval`: compare an estimated trajectory with ground truth (both TUM files): ATE after
// alignment, RPE over path segments, coverage and the absolute ENU error, as a table and JSON.
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "eval/metrics.hpp"
#include "eval/report.hpp"
#include "eval/tum_io.hpp"

namespace livgo::cli {

namespace {

struct EvalArgs {
  std::string ground_truth;
  std::string estimate;
  std::string align = "se3";
  double max_dt_s = 0.01;
  std::string json_path;
};

void write_json_file(const std::string& path, const nlohmann::json& document) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write");
  out << document.dump(2) << "\n";
  out.flush();
  if (!out) throw Error(path + ": write failed");
}

void run_eval(const EvalArgs& args) {
  const eval::Trajectory gt = eval::read_tum(args.ground_truth);
  const eval::Trajectory est = eval::read_tum(args.estimate);
  eval::EvalOptions options;
  options.association.max_dt_s = args.max_dt_s;
  options.align = *eval::parse_align_mode(args.align);  // CLI::IsMember checked the name
  eval::EvalResult result;
  try {
    result = eval::evaluate(gt, est, options);
  } catch (const Error& e) {
    // The metric code does not know the file names; the user needs them.
    throw InputError(args.estimate,
                     std::string(e.what()) + " (ground truth " + args.ground_truth + ")");
  }
  if (result.origin_handling == eval::OriginHandling::assumed) {
    spdlog::warn(
        "only one of the two files declares an ENU origin: taking both to be in the same "
        "frame");
  }
  const eval::ReportInputs inputs{args.ground_truth, args.estimate};
  std::cout << eval::format_table(result, inputs);
  if (!args.json_path.empty()) write_json_file(args.json_path, eval::to_json(result, inputs));
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "eval", "Compare an estimated trajectory with ground truth (ATE, RPE, coverage, ENU error)");
  // --gt/--est are required unless a subcommand (`livgo eval suite`) is given: checked in the
  // callback, since CLI11 would otherwise demand them of `livgo eval suite` too.
  auto* gt = cmd->add_option("--gt", args->ground_truth, "ground truth, TUM (t x y z qx qy qz qw)")
                 ->check(CLI::ExistingFile);
  auto* est = cmd->add_option("--est", args->estimate,
                              "estimate, TUM; moved into the ground truth's ENU "
                              "frame when the origins differ")
                  ->check(CLI::ExistingFile);
  cmd->add_option("--align", args->align, "alignment before ATE/RPE: se3, sim3 or none")
      ->check(CLI::IsMember({"se3", "sim3", "none"}))
      ->capture_default_str();
  cmd->add_option("--max-dt", args->max_dt_s,
                  "largest time difference to a ground-truth pose used in matching, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--json", args->json_path, "also write every figure to this JSON file");
  cmd->require_subcommand(0, 1);
  cmd->callback([args, cmd, gt, est] {
    if (!cmd->get_subcommands().empty()) return;  // `livgo eval suite ...` ran instead
    if (gt->count() == 0) throw CLI::RequiredError("--gt");
    if (est->count() == 0) throw CLI::RequiredError("--est");
    run_eval(*args);
  });
}

}  // namespace livgo::cli
