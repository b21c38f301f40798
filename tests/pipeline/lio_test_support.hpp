#pragma once
// Shared by the pipeline tests: the 20 s simulated campus log (ctest fixture
// simulate.campus_lio_log) and LIO accuracy against its ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "eval/metrics.hpp"
#include "eval/suite.hpp"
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

// ATE translation RMSE after SE3 alignment of a G-frame trajectory against the truth. The LIO
// runs on the recorder's clock, the truth on GPS time; recovering the offset is the fusion's
// job (DTW), so accuracy tests shift by the simulator's true value.
inline double lio_ate_m(const eval::Trajectory& estimate, const std::string& log_dir) {
  const eval::LogTruth truth = eval::read_log_truth(log_dir);
  eval::Trajectory shifted = estimate;
  for (auto& p : shifted.poses) p.time = p.time.add_seconds(truth.gnss_time_offset_s);
  eval::EvalOptions options;
  options.align = eval::AlignMode::se3;
  return eval::evaluate(truth.gt, shifted, options).ate_translation_m.rmse;
}

}  // namespace livgo::test
