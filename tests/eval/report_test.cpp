#include "eval/report.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace livgo::eval {
namespace {

EvalResult sample_result() {
  Trajectory gt;
  for (int i = 0; i < 200; ++i) {
    StampedPose p;
    p.time = Time::from_ns(1400000000LL * Time::kNsPerSecond + i * 100'000'000LL);
    p.position = Eigen::Vector3d(0.5 * i, 0.1 * std::sin(i), 0.01 * i);  // ~105 m
    gt.poses.push_back(p);
  }
  gt.enu_origin = geo::Geodetic{31.0256, 121.442, 12.0};
  Trajectory est = gt;
  for (StampedPose& p : est.poses) p.position.z() += 0.25;
  EvalOptions options;
  options.align = AlignMode::none;
  return evaluate(gt, est, options);
}

TEST(Report, JsonHoldsEveryFigure) {
  const EvalResult r = sample_result();
  const nlohmann::json j = to_json(r, ReportInputs{"gt.tum", "est.tum"});
  EXPECT_EQ(j["inputs"]["ground_truth"], "gt.tum");
  EXPECT_EQ(j["options"]["align"], "none");
  EXPECT_DOUBLE_EQ(j["options"]["max_dt_s"].get<double>(), 0.01);
  EXPECT_EQ(j["matched_poses"], 200);
  EXPECT_EQ(j["origins"]["handling"], "same");
  EXPECT_DOUBLE_EQ(j["origins"]["ground_truth"]["latitude_deg"].get<double>(), 31.0256);
  EXPECT_DOUBLE_EQ(j["ate"]["translation_m"]["rmse"].get<double>(), r.ate_translation_m.rmse);
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), 0.25, 1e-12);
  for (const char* key : {"count", "rmse", "mean", "median", "max", "min", "std"}) {
    EXPECT_TRUE(j["ate"]["rotation_deg"].contains(key)) << key;
  }
  EXPECT_NEAR(j["enu_unaligned"]["vertical_rmse_m"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(j["coverage"]["matched_poses"], 200);
  EXPECT_EQ(j["alignment"]["rotation"].size(), 3u);
  ASSERT_EQ(j["rpe"].size(), 3u);
  EXPECT_EQ(j["rpe"][0]["delta_m"], 1.0);
  EXPECT_FALSE(j["rpe"][0]["skipped"].get<bool>());
  EXPECT_TRUE(j["rpe"][2]["skipped"].get<bool>());  // 100 m segments do not fit twice
}

TEST(Report, TableNamesEveryMetricWithinHundredColumns) {
  const std::string table = format_table(sample_result(), ReportInputs{"gt.tum", "est.tum"});
  for (const char* part :
       {"ATE translation", "ATE rotation", "RPE 1 m translation", "RPE 10 m rotation", "RPE 100 m",
        "skipped", "horizontal RMSE", "vertical RMSE 0.2500", "matched       200 of 200"}) {
    EXPECT_NE(table.find(part), std::string::npos) << part << "\n" << table;
  }
  size_t start = 0;
  for (size_t end; (end = table.find('\n', start)) != std::string::npos; start = end + 1) {
    EXPECT_LE(end - start, 100u) << table.substr(start, end - start);
  }
}

}  // namespace
}  // namespace livgo::eval
