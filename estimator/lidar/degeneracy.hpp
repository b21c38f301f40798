#pragma once
// LiDAR degeneracy measure (paper, "Degeneracy-Dependent Adaptive Rejection"): the smallest
// eigenvalue of the LiDAR update's information H^T V^-1 H on the position and on the rotation
// block, averaged over a sliding window of frames against ping-pong switching. Position is
// what corridors and open fields fail to constrain, so its smoothed value decides the mode;
// rotation is reported alongside. Units: 1/m^2 (position) and 1/rad^2 (rotation).
#include <deque>

#include "core/config.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::lidar {

// YAML section `degeneracy`.
struct DegeneracyOptions {
  int window_frames = 10;
  double threshold = 2000.0;  // smoothed position lambda_min below this: degenerate (Mode B)
  void bind(ConfigSection& s);
};

struct DegeneracyMeasure {
  double lambda_min_position = 0.0;
  double lambda_min_rotation = 0.0;
  double lambda_max_position = 0.0;  // for the conditioning (lambda_min / lambda_max)
  double smoothed_position = 0.0;
  double smoothed_rotation = 0.0;
  bool degenerate = true;
};

// Smallest eigenvalues of the pose blocks of an information matrix (no smoothing).
DegeneracyMeasure pose_information_eigenvalues(const esikf::Covariance& information);

class DegeneracyMonitor {
 public:
  explicit DegeneracyMonitor(DegeneracyOptions options) : options_(options) {}
  DegeneracyMeasure add(const esikf::Covariance& information);
  void reset() { window_.clear(); }

 private:
  DegeneracyOptions options_;
  std::deque<DegeneracyMeasure> window_;
};

}  // namespace livgo::lidar
