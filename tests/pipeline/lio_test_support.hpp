#pragma once
// Shared by the pipeline tests: the 20 s simulated campus log (ctest fixture
// simulate.campus_lio_log) and LIO accuracy against its ground truth.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "eval/metrics.hpp"
#include "eval/tum_io.hpp"

namespace livgo::test {

inline std::string lio_log_dir() { return LIVGO_LIO_LOG; }

#define LIVGO_REQUIRE_LIO_LOG()                                                         \
  do {                                                                                  \
    if (!std::filesystem::exists(::livgo::test::lio_log_dir() + "/log.bag")) {          \
      GTEST_SKIP() << ::livgo::test::lio_log_dir()                                      \
                   << " missing: run through ctest (fixture simulate.campus_lio_log)";  \
    }                                                                                   \
  } while (0)

// The LIO runs on the recorder's clock; the truth is in GPS time. Recovering the offset is
// the fusion's job (DTW), so accuracy tests shift by the simulator's true value.
inline double true_time_offset_s(const std::string& log_dir) {
  return YAML::LoadFile(log_dir + "/scenario.yaml")["truth"]["gnss_time_offset_s"].as<double>();
}

// ATE translation RMSE after SE3 alignment of a G-frame trajectory against the truth.
inline double lio_ate_m(const eval::Trajectory& estimate, const std::string& log_dir) {
  eval::Trajectory shifted = estimate;
  const double offset = true_time_offset_s(log_dir);
  for (auto& p : shifted.poses) p.time = p.time.add_seconds(offset);
  const eval::Trajectory gt = eval::read_tum(log_dir + "/groundtruth.tum");
  eval::EvalOptions options;
  options.align = eval::AlignMode::se3;
  return eval::evaluate(gt, shifted, options).ate_translation_m.rmse;
}

}  // namespace livgo::test
