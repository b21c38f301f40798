#pragma once
// The outputs' correction of the span before the georeference (fusion/bootstrap_smoother.hpp):
// what the trajectory's poses and the filter's position covariances of that span, with the
// georeference's bootstrap samples, give per pose.
#include <Eigen/Core>
#include <vector>

#include "eval/tum_io.hpp"
#include "estimator/fusion/bootstrap_smoother.hpp"
#include "estimator/fusion/gnss_fusion.hpp"

namespace livgo::pipeline {

// What the filter said of one trajectory pose.
struct PoseConfidence {
  Eigen::Matrix3d position_covariance_G = Eigen::Matrix3d::Zero();
  double lidar_information = 0.0;  // the frame's smoothed position lambda_min, m^-2
};

struct SpanCorrection {
  std::vector<Eigen::Vector3d> by_pose;  // ENU, for the first by_pose.size() poses
  double rms_m = 0.0, max_m = 0.0;
  int fixes = 0;
};

// `trajectory` in LIVO time (G); `confidence` one per pose.
// `join_shift_G`: what the outputs moved the first pose after the georeference by (the
// smoother's change there), so that the span still joins it.
SpanCorrection bootstrap_span_correction(const fusion::Georeference& g,
                                         const eval::Trajectory& trajectory,
                                         const std::vector<PoseConfidence>& confidence,
                                         const Eigen::Vector3d& join_shift_G = Eigen::Vector3d::Zero(),
                                         const fusion::SpanSmootherOptions& options = {});

}  // namespace livgo::pipeline
