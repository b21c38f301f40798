#include "estimator/lidar/start_motion.hpp"

#include "estimator/lidar/registration.hpp"

namespace livgo::lidar {

void StartMotionOptions::bind(ConfigSection& s) {
  s.field("enable", enable, "the start's velocity from the first two scans when they moved");
  s.field("min_speed_mps", min_speed_mps, "slower than this between them: a standing start, m/s");
  s.field("min_information", min_information,
          "the registration's position lambda_min needed to trust it, m^-2");
  s.field("coarse_voxel_m", coarse_voxel_m, "voxel of the coarse first registration, m");
  s.field("coarse_sigma_m", coarse_sigma_m, "its first-round position prior, m");
  s.field("velocity_sigma_mps", velocity_sigma_mps, "velocity sigma when set from the scans");
}

StartMotion register_start_scans(const std::vector<Eigen::Vector3d>& first,
                                 const std::vector<Eigen::Vector3d>& second,
                                 const Eigen::Matrix3d& guess_rotation,
                                 const Eigen::Vector3d& guess_translation,
                                 const StartMotionOptions& options,
                                 const VoxelMapOptions& map_options,
                                 const PointToPlaneOptions& noise) {
  StartMotion out;
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  guess.linear() = guess_rotation;
  guess.translation() = guess_translation;
  // Coarse to fine: big voxels first, so a point a metre or two off still finds its plane
  // among the neighbours, then half of that from there. (The scans are the odometry's
  // downsampled points: the map's own 0.5 m voxels hold too few of them to be planes.)
  Eigen::Isometry3d estimate = guess;
  double sigma = options.coarse_sigma_m;
  bool any = false;
  for (const double voxel : {options.coarse_voxel_m, 0.5 * options.coarse_voxel_m}) {
    VoxelMapOptions stage_map = map_options;
    stage_map.voxel_size = voxel;
    RegistrationOptions stage;
    stage.downsample_voxel_m = 0.25 * voxel;
    stage.initial_position_sigma_m = sigma;
    stage.final_position_sigma_m = 0.1 * voxel;
    const RegistrationResult r = register_scan(second, first, estimate, stage, stage_map, noise);
    if (r.matched == 0 || !r.target_T_source.translation().allFinite() ||
        r.lambda_min_position < options.min_information) {
      if (!any) out.lambda_min_position = r.lambda_min_position;
      break;
    }
    estimate = r.target_T_source;
    out.lambda_min_position = r.lambda_min_position;
    any = true;
    sigma = 0.5 * voxel;
  }
  out.translation = estimate.translation();
  if (!any) {
    out.reason = "the first two scans hold the position weakly (lambda_min " +
                 std::to_string(static_cast<int>(out.lambda_min_position)) + " m^-2)";
  } else {
    out.measured = true;
  }
  return out;
}

}  // namespace livgo::lidar
