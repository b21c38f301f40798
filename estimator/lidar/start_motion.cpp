#include "estimator/lidar/start_motion.hpp"

#include <cmath>
#include <string>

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
  s.field("gnss_speed", gnss_speed,
          "when the scans cannot tell: the first GNSS velocity along the forward axis");
  s.field("gnss_min_speed_mps", gnss_min_speed_mps,
          "only when the GNSS horizontal speed is above this, m/s");
  s.field("forward_axis_imu", forward_axis_imu, "the platform's forward direction, IMU frame");
  s.field("forward_sigma_deg", forward_sigma_deg,
          "how far the motion may point off the forward axis (crab, sideslip), deg");
  s.field("gnss_wait_s", gnss_wait_s,
          "how long after initialisation a GNSS velocity may decide, s");
  s.field("gnss_tilt_fit_s", gnss_tilt_fit_s,
          "after such a start: the gravity tilted by GNSS's velocity change against the IMU's "
          "over this span, s (0: off)");
}

GnssStartVelocity start_velocity_from_gnss(const Eigen::Matrix3d& R_G_imu,
                                           const Eigen::Vector3d& up_G,
                                           const Eigen::Vector3d& gnss_velocity_enu,
                                           const Eigen::Vector3d& odometry_velocity_G,
                                           const StartMotionOptions& options) {
  GnssStartVelocity out;
  const double speed = gnss_velocity_enu.norm();
  const double horizontal = std::hypot(gnss_velocity_enu.x(), gnss_velocity_enu.y());
  if (!(horizontal >= options.gnss_min_speed_mps)) {
    out.reason = "GNSS sees the start slower than start_motion.gnss_min_speed_mps (" +
                 std::to_string(horizontal) + " m/s horizontally, " + std::to_string(speed) +
                 " m/s in all)";
    return out;
  }
  if (odometry_velocity_G.norm() >= 0.5 * speed) {
    out.reason = "the odometry already moves (" + std::to_string(odometry_velocity_G.norm()) +
                 " m/s, GNSS " + std::to_string(speed) + " m/s)";
    return out;
  }
  const Eigen::Vector3d up = up_G.normalized();
  const Eigen::Vector3d forward = R_G_imu * options.forward_axis_imu.normalized();
  const Eigen::Vector3d level = forward - forward.dot(up) * up;
  if (level.norm() < 0.3) {  // steeper than about 73 degrees: no heading from it
    out.reason = "the forward axis points too far up or down for a heading";
    return out;
  }
  const Eigen::Vector3d along = level.normalized();
  const Eigen::Vector3d across = up.cross(along);
  const Eigen::Vector3d east_north_heading(gnss_velocity_enu.x() / horizontal,
                                           gnss_velocity_enu.y() / horizontal, 0.0);
  Eigen::Matrix3d G_basis, enu_basis;
  G_basis << along, across, up;
  enu_basis << east_north_heading, Eigen::Vector3d::UnitZ().cross(east_north_heading),
      Eigen::Vector3d::UnitZ();
  out.G_R_enu = G_basis * enu_basis.transpose();
  out.velocity_G = out.G_R_enu * gnss_velocity_enu;
  const double sv = options.velocity_sigma_mps;
  const double sc = std::max(sv, horizontal * std::sin(options.forward_sigma_deg * M_PI / 180.0));
  out.covariance = sv * sv * (along * along.transpose() + up * up.transpose()) +
                   sc * sc * across * across.transpose();
  out.set = true;
  return out;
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
