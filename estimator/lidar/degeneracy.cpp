#include "estimator/lidar/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace livgo::lidar {

void DegeneracyOptions::bind(ConfigSection& s) {
  s.field("window_frames", window_frames, "frames in the smoothing window");
  s.field("threshold", threshold,
          "smoothed position lambda_min (1/m^2) below which LiDAR is degenerate");
}

namespace {
Eigen::Vector3d eigenvalues(const Eigen::Matrix3d& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(0.5 * (m + m.transpose()),
                                                              Eigen::EigenvaluesOnly);
  return solver.eigenvalues().cwiseMax(0.0);  // ascending
}
}  // namespace

DegeneracyMeasure pose_information_eigenvalues(const esikf::Covariance& information) {
  DegeneracyMeasure d;
  const Eigen::Vector3d pos =
      eigenvalues(information.block<3, 3>(esikf::idx::pos, esikf::idx::pos));
  d.lambda_min_position = pos[0];
  d.lambda_max_position = pos[2];
  d.lambda_min_rotation =
      eigenvalues(information.block<3, 3>(esikf::idx::rot, esikf::idx::rot))[0];
  d.smoothed_position = d.lambda_min_position;
  d.smoothed_rotation = d.lambda_min_rotation;
  return d;
}

DegeneracyMeasure DegeneracyMonitor::add(const esikf::Covariance& information) {
  DegeneracyMeasure d = pose_information_eigenvalues(information);
  window_.push_back(d);
  while (static_cast<int>(window_.size()) > std::max(1, options_.window_frames)) {
    window_.pop_front();
  }
  double pos = 0.0, rot = 0.0;
  for (const auto& w : window_) {
    pos += w.lambda_min_position;
    rot += w.lambda_min_rotation;
  }
  d.smoothed_position = pos / static_cast<double>(window_.size());
  d.smoothed_rotation = rot / static_cast<double>(window_.size());
  d.degenerate = d.smoothed_position < options_.threshold;
  return d;
}

}  // namespace livgo::lidar
