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
  // When the scans cannot tell (a flight in level cruise over gentle ground: the pair holds
  // 400-500 m^-2 horizontally) and GNSS is on, the first GNSS Doppler velocity decides: a
  // platform the IMU calls static that GNSS sees moving gets the GNSS speed along its
  // forward axis (a fixed wing's nose, a car's bonnet), the map restarts. Cross-track the
  // velocity is uncertain by the speed times sin(forward_sigma_deg) (crab in wind, sideslip).
  bool gnss_speed = true;
  // Only above this GNSS speed, m/s: slower starts the odometry catches up with by itself (the
  // suite's flight accelerates from rest, 0.24 m/s at the first GNSS epoch), and a standing
  // receiver's Doppler noise must not restart the map.
  double gnss_min_speed_mps = 2.0;
  Eigen::Vector3d forward_axis_imu = Eigen::Vector3d::UnitX();
  double forward_sigma_deg = 1.0;
  // The decision waits at most this long after the IMU initialisation for a GNSS velocity, s.
  double gnss_wait_s = 5.0;
  // Such a start's gravity came from a window the IMU called static but that was not (a
  // cruising flight's speed changes by tenths of m/s^2: 20 mrad of tilt, which then drives
  // the horizontal velocity off by that much every second). After this long the velocity's
  // change by GNSS is compared with the IMU's and the gravity tilted by the difference; the
  // velocity is set again. 0: no such correction. s.
  double gnss_tilt_fit_s = 2.0;
  void bind(ConfigSection& s);
};

// The start velocity from a GNSS velocity when the scans could not measure it (see
// StartMotionOptions::gnss_speed). `R_G_imu`: the IMU's attitude; `up_G`: unit, against
// gravity; `gnss_velocity_enu`: the Doppler velocity (ENU, m/s); `odometry_velocity_G`: what
// the filter has now. Not `set` (with the reason) when GNSS says standing or slower than
// gnss_min_speed_mps, when the odometry
// already moves at about the GNSS speed, or when the forward axis points up or down.
struct GnssStartVelocity {
  bool set = false;
  std::string reason;
  Eigen::Vector3d velocity_G = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // ENU to G: the turn about the vertical that puts the GNSS velocity's heading on the
  // forward axis's (G's gravity-aligned; the tilt between the two is ignored).
  Eigen::Matrix3d G_R_enu = Eigen::Matrix3d::Identity();
};
GnssStartVelocity start_velocity_from_gnss(const Eigen::Matrix3d& R_G_imu,
                                           const Eigen::Vector3d& up_G,
                                           const Eigen::Vector3d& gnss_velocity_enu,
                                           const Eigen::Vector3d& odometry_velocity_G,
                                           const StartMotionOptions& options);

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
