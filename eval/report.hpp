#pragma once
// Presenting an EvalResult: a table for the terminal and a JSON document with every figure.
#include <nlohmann/json.hpp>
#include <string>

#include "eval/metrics.hpp"

namespace livgo::eval {

// Where the trajectories came from, echoed in the report.
struct ReportInputs {
  std::string ground_truth;
  std::string estimate;
};

// Fixed-width text, one figure per cell, lines under 100 columns.
std::string format_table(const EvalResult& result, const ReportInputs& inputs);

// Keys: inputs, options, origins, alignment, matched_poses, interpolated_poses,
// gt_path_length_m, coverage, ate {translation_m, rotation_deg}, enu_unaligned, rpe [...].
// Statistics objects hold count, rmse, mean, median, max, min, std. Units are in the key names.
nlohmann::json to_json(const EvalResult& result, const ReportInputs& inputs);

}  // namespace livgo::eval
