#pragma once
// Scan-to-map registration with the estimator's own point-to-plane update, no IMU: the target
// builds a VoxelMap, the source is registered against it from an initial guess. It backs
// `livgo lidar register`, with which users check their LiDAR settings on their own scans, and
// it tests the LiDAR update on real geometry.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/config.hpp"
#include "estimator/lidar/point_to_plane.hpp"
#include "estimator/lidar/voxel_map.hpp"

namespace livgo::lidar {

// YAML section `registration` (map and noise come from `voxel_map` and `lidar_update`).
struct RegistrationOptions {
  double downsample_voxel_m = 0.2;  // of the source, before matching
  int max_rounds = 30;              // updates, each re-associating from the current estimate
  // Prior of the first round; later rounds shrink it so the gate tightens as it converges.
  double initial_position_sigma_m = 1.0;
  double initial_rotation_sigma_rad = 0.05;
  double final_position_sigma_m = 0.05;
  double final_rotation_sigma_rad = 0.005;
  double converged_position_m = 1e-4;
  double converged_rotation_rad = 1e-5;
  void bind(ConfigSection& s);
};

struct RegistrationResult {
  Eigen::Isometry3d target_T_source = Eigen::Isometry3d::Identity();
  size_t source_points = 0;   // after downsampling
  size_t target_planes = 0;
  size_t matched = 0;         // in the last round
  double rms_m = 0.0;         // point-to-plane residuals of the matched points
  double median_abs_m = 0.0;
  int rounds = 0;
  bool converged = false;
  // Smallest eigenvalues of the final information (1/m^2 position, 1/rad^2 rotation).
  double lambda_min_position = 0.0;
  double lambda_min_rotation = 0.0;
};

// Points in their sensor frames (the noise model uses their range from the origin).
RegistrationResult register_scan(const std::vector<Eigen::Vector3d>& source,
                                 const std::vector<Eigen::Vector3d>& target,
                                 const Eigen::Isometry3d& initial_target_T_source,
                                 const RegistrationOptions& options,
                                 const VoxelMapOptions& map_options,
                                 const PointToPlaneOptions& noise);

}  // namespace livgo::lidar
