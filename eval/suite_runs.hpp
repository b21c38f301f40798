#pragma once
// The suite's configurations that run livgo's own pipeline (registered in suite.cpp).
#include "eval/suite.hpp"

namespace livgo::eval {

// `livgo map` with GNSS off on the simulated log: the LIO trajectory in its G frame, shifted
// from the recorder's clock onto GPS time by the simulator's true offset (recovering that
// offset is the fusion's DTW step, not the odometry's), the Mode A/B timeline from the
// degeneracy measure, and degeneracy fractions per scenario region.
RunOutput run_lio(const RunContext& ctx);

}  // namespace livgo::eval
