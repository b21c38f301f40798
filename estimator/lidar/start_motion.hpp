#pragma once
// The velocity at the start from the first two scans. The IMU cannot tell standing still from
// moving straight at a steady speed (a car cruising, a flight in level cruise): both read
// gravity and no rotation, so the initialiser calls either "static" and sets the velocity to
// zero. At 10 m/s the next scan is then a metre from where the filter puts it, beyond the
// point-to-plane gates, and the odometry stays near standing still (the simulated urban drive
// started 30 s in: 0.2 m/s after 5 s, never georeferenced). So the second scan is registered to
// the first with a coarse map (2 m voxels: a search of metres), then with 1 m voxels from
// there; a displacement the registration holds well says how fast the rig was going.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "estimator/lidar/point_to_plane.hpp"
#include "estimator/lidar/voxel_map.hpp"

namespace livgo::lidar {

// YAML section `start_motion`.
struct StartMotionOptions {
  bool enable = true;
  // Slower than this between the two scans: the start stands (the initialiser's own velocity is
  // kept), m/s.
  double min_speed_mps = 0.5;
  // The registration's position lambda_min must reach this, m^-2 (a ground-only scan holds
  // nothing horizontal: no velocity from it).
  double min_information = 1000.0;
  double coarse_voxel_m = 2.0;
  double coarse_sigma_m = 3.0;       // first-round position prior of the coarse registration
  double velocity_sigma_mps = 0.3;   // the velocity's sigma when it is set from the scans
  void bind(ConfigSection& s);
};

struct StartMotion {
  bool measured = false;  // the registration held (matches, information above the floor)
  std::string reason;     // why not, when not
  // The second scan's IMU position in the first one's IMU frame (the rotation between them
  // is the IMU's, which the registration only refines).
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double lambda_min_position = 0.0;
};

// `first` and `second`: the scans' points in their IMU frames; `guess_*`: the second pose in
// the first's frame by the IMU (the rotation matters, the translation is what is sought).
StartMotion register_start_scans(const std::vector<Eigen::Vector3d>& first,
                                 const std::vector<Eigen::Vector3d>& second,
                                 const Eigen::Matrix3d& guess_rotation,
                                 const Eigen::Vector3d& guess_translation,
                                 const StartMotionOptions& options,
                                 const VoxelMapOptions& map_options,
                                 const PointToPlaneOptions& noise);

}  // namespace livgo::lidar
