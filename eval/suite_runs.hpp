#pragma once
// The suite's configurations that run livgo's own pipeline (registered in suite.cpp).
#include "estimator/fusion/gnss_fusion.hpp"
#include "eval/suite.hpp"

namespace livgo::eval {

// `livgo map` with GNSS off on the simulated log: the LIO trajectory in its G frame, shifted
// from the recorder's clock onto GPS time by the simulator's true offset (recovering that
// offset is the fusion's DTW step, not the odometry's), the Mode A/B timeline from the
// degeneracy measure, and degeneracy fractions per scenario region.
RunOutput run_lio(const RunContext& ctx);

// `livgo map` with GNSS fusion: trajectory_enu.tum (GPS time through the run's own estimated
// offset), the Mode A/B timeline of gnss.csv, the time-offset and lever-arm errors.
RunOutput run_lio_gnss(const RunContext& ctx, fusion::Rejection rejection);

// `livgo gnss solve --mode filter` on the log's RINEX files: antenna positions.
RunOutput run_gnss_filter(const RunContext& ctx);

}  // namespace livgo::eval
