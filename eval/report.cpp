#include "eval/report.hpp"

#include <cstdio>
#include <sstream>

namespace livgo::eval {

namespace {

const char* to_string(OriginHandling how) {
  switch (how) {
    case OriginHandling::same:
      return "same";
    case OriginHandling::reexpressed:
      return "reexpressed";
    case OriginHandling::assumed:
      return "assumed_same";
  }
  return "same";
}

std::string format(const char* pattern, double a) {
  char text[128];
  std::snprintf(text, sizeof(text), pattern, a);
  return text;
}

// "  name             rmse      mean    median       max       std     count"
std::string stats_row(const std::string& name, const ErrorStats& s, const char* unit) {
  char text[160];
  std::snprintf(text, sizeof(text), "  %-22s %10.4f %10.4f %10.4f %10.4f %10.4f %8zu  %s\n",
                name.c_str(), s.rmse, s.mean, s.median, s.max, s.std, s.count, unit);
  return text;
}

std::string origin_text(const std::optional<geo::Geodetic>& origin) {
  if (!origin) return "none declared";
  char text[96];
  std::snprintf(text, sizeof(text), "%.9f %.9f %.4f", origin->latitude_deg, origin->longitude_deg,
                origin->height_m);
  return text;
}

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"max", s.max},     {"min", s.min},   {"std", s.std}};
}

nlohmann::json origin_json(const std::optional<geo::Geodetic>& origin) {
  if (!origin) return nullptr;
  return {{"latitude_deg", origin->latitude_deg},
          {"longitude_deg", origin->longitude_deg},
          {"height_m", origin->height_m}};
}

nlohmann::json alignment_json(const EvalResult& r) {
  nlohmann::json rotation = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    rotation.push_back(
        {r.alignment.rotation(i, 0), r.alignment.rotation(i, 1), r.alignment.rotation(i, 2)});
  }
  const Eigen::Vector3d& t = r.alignment.translation;
  return {{"mode", to_string(r.options.align)},
          {"scale", r.alignment.scale},
          {"rotation", rotation},
          {"translation_m", {t.x(), t.y(), t.z()}}};
}

}  // namespace

std::string format_table(const EvalResult& r, const ReportInputs& inputs) {
  std::ostringstream out;
  out << "ground truth  " << inputs.ground_truth << "  (origin " << origin_text(r.gt_origin)
      << ")\n";
  out << "estimate      " << inputs.estimate << "  (origin " << origin_text(r.est_origin) << ", "
      << to_string(r.origin_handling) << ")\n";
  out << "matched       " << r.matched << " of " << r.coverage.estimate_poses << " poses ("
      << format("%.1f%%", 100.0 * r.coverage.count_fraction) << "), " << r.interpolated
      << " interpolated, max-dt " << format("%g", r.options.association.max_dt_s) << " s\n";
  out << "covered       " << format("%.1f%%", 100.0 * r.coverage.time_fraction)
      << " of the estimate's " << format("%.3f", r.coverage.estimate_span_s) << " s\n";
  out << "gt path       " << format("%.3f", r.gt_path_length_m) << " m\n";
  out << "alignment     " << to_string(r.options.align) << ", scale "
      << format("%.9f", r.alignment.scale) << ", translation "
      << format("%.4f", r.alignment.translation.norm()) << " m\n\n";
  char header[160];
  std::snprintf(header, sizeof(header), "  %-22s %10s %10s %10s %10s %10s %8s\n", "metric", "rmse",
                "mean", "median", "max", "std", "count");
  out << header;
  out << stats_row("ATE translation", r.ate_translation_m, "m");
  out << stats_row("ATE rotation", r.ate_rotation_deg, "deg");
  for (const RpeResult& rpe : r.rpe) {
    const std::string name = "RPE " + format("%g", rpe.delta_m) + " m";
    if (rpe.pairs == 0) {
      out << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 0, ' ')
          << "  skipped: trajectory shorter than two segments\n";
      continue;
    }
    out << stats_row(name + " translation", rpe.translation_m, "m");
    out << stats_row(name + " rotation", rpe.rotation_deg, "deg");
  }
  const EnuError& e = r.enu_unaligned;
  out << "\nabsolute ENU error, no alignment (what georeferencing promises):\n"
      << "  horizontal RMSE " << format("%.4f", e.horizontal_rmse_m) << " m (max "
      << format("%.4f", e.horizontal_max_m) << " m), vertical RMSE "
      << format("%.4f", e.vertical_rmse_m) << " m (max " << format("%.4f", e.vertical_max_m)
      << " m)\n";
  return out.str();
}

nlohmann::json to_json(const EvalResult& r, const ReportInputs& inputs) {
  nlohmann::json rpe = nlohmann::json::array();
  for (const RpeResult& x : r.rpe) {
    rpe.push_back({{"delta_m", x.delta_m},
                   {"pairs", x.pairs},
                   {"skipped", x.pairs == 0},
                   {"translation_m", stats_json(x.translation_m)},
                   {"rotation_deg", stats_json(x.rotation_deg)}});
  }
  const Coverage& c = r.coverage;
  const EnuError& e = r.enu_unaligned;
  return {
      {"inputs", {{"ground_truth", inputs.ground_truth}, {"estimate", inputs.estimate}}},
      {"options",
       {{"align", to_string(r.options.align)},
        {"max_dt_s", r.options.association.max_dt_s},
        {"rpe_deltas_m", r.options.rpe_deltas_m}}},
      {"origins",
       {{"ground_truth", origin_json(r.gt_origin)},
        {"estimate", origin_json(r.est_origin)},
        {"handling", to_string(r.origin_handling)}}},
      {"alignment", alignment_json(r)},
      {"matched_poses", r.matched},
      {"interpolated_poses", r.interpolated},
      {"gt_path_length_m", r.gt_path_length_m},
      {"coverage",
       {{"estimate_poses", c.estimate_poses},
        {"matched_poses", c.matched_poses},
        {"count_fraction", c.count_fraction},
        {"estimate_span_s", c.estimate_span_s},
        {"matched_span_s", c.matched_span_s},
        {"time_fraction", c.time_fraction}}},
      {"ate",
       {{"translation_m", stats_json(r.ate_translation_m)},
        {"rotation_deg", stats_json(r.ate_rotation_deg)}}},
      {"enu_unaligned",
       {{"horizontal_rmse_m", e.horizontal_rmse_m},
        {"vertical_rmse_m", e.vertical_rmse_m},
        {"rmse_3d_m", e.rmse_3d_m},
        {"horizontal_max_m", e.horizontal_max_m},
        {"vertical_max_m", e.vertical_max_m}}},
      {"rpe", rpe},
  };
}

}  // namespace livgo::eval
