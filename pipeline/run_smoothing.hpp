#pragma once
// The smoothed run (esikf/rts_smoother.hpp) applied to the outputs: the trajectory's poses
// after the georeference take the smoothed states, and each frame's map points move with
// their frame's pose.
#include <vector>

#include "estimator/esikf/state.hpp"
#include "eval/tum_io.hpp"
#include "pipeline/map_accumulator.hpp"

namespace livgo::pipeline {

struct RunSmoothing {
  size_t poses = 0;        // poses replaced
  size_t map_frames = 0;   // frames whose map points moved
  double position_rms_m = 0.0, position_max_m = 0.0;  // smoothed minus filtered
  double rotation_max_deg = 0.0;
  Eigen::Vector3d first_change_G = Eigen::Vector3d::Zero();  // of the first pose replaced
};

// `smoothed`: states in time order at LiDAR frame times (LIVO time, G); poses and map frames
// are matched to them by time.
RunSmoothing apply_smoothing(const std::vector<esikf::State>& smoothed,
                             eval::Trajectory& trajectory, MapAccumulator& map);

}  // namespace livgo::pipeline
