#pragma once
// The LiDAR measurement model of the iterated update: each undistorted point, moved into the
// map's frame by the current iterate, against the VoxelMap plane it falls on (paper eq. for
// r_L, with livgo's map offset m: the map frame is G shifted by m).
//   h_j(x) = n_j^T (R p_j + t - m - q_j),  residual r_j = 0 - h_j
//   dh/d(dtheta) = -n^T R hat(p_j),  dh/d(dp) = n^T,  dh/d(dm) = -n^T
//   var_j = J_plane C_plane J_plane^T + n^T R C_j R^T n,  J_plane = [(R p_j + t - m - q)^T, -n^T]
#include <Eigen/Core>
#include <vector>

#include "core/config.hpp"
#include "estimator/esikf/iterated_update.hpp"
#include "estimator/lidar/voxel_map.hpp"

namespace livgo::lidar {

// YAML section `lidar_update`.
struct PointToPlaneOptions {
  double range_sigma_m = 0.02;         // along the ray (FAST-LIVO2 Avia: ranging_cov 0.04)
  double bearing_sigma_rad = 0.0017;   // across it (0.1 deg)
  double min_variance_m2 = 1e-6;       // floor of a residual's variance
  // Pose directions where the scan's information (m^-2; rotation counted as the motion of a
  // point rotation_scale_m away) is below this are left to the IMU (see Linearization). On
  // the simulator's flat `open` ground the horizontal information is 1-300 m^-2 and pure
  // artefact; well-structured frames have 1e4-1e6 in every direction.
  double min_information = 1000.0;
  // Hysteresis of that floor: once the recent frames' smoothed position information
  // (DegeneracyMeasure) falls below min_information after having reached this many times it
  // (WeakFloorState), the floor is this many times higher until the smoothed information
  // reaches the higher floor again. A direction that has just
  // been weak and comes back marginally above the floor is its planes' noise, not structure (a
  // corridor's axis flickers between 600 and 1800 m^-2). 1: off. Off: campus LIO median ATE
  // over seeds 1-18 1.30 m off, 1.13 m at 3 (README, "Seeds no setting was chosen on").
  double weak_floor_hysteresis = 1.0;
  // Along a dropped position direction, what the update leaves to the IMU
  // (Linearization::freeze_weak_motion): off, position_velocity or with_accel_bias. Off:
  // campus LIO median over seeds 1-18 1.30 m; with_accel_bias and min_information 2500: 1.11,
  // and 0.60 against 1.31 on seeds 19-27 (README, "The corridor against its entry state").
  // config/presets/handheld.yaml sets both.
  esikf::WeakMotionFreeze freeze_weak_motion = esikf::WeakMotionFreeze::off;
  // The horizontal accelerometer bias is left to the prior (Linearization::held_accel_bias)
  // until the rig has turned by this much about gravity since the first update. A static start
  // leaves only the sum of that bias and the gravity tilt known, and so does a straight walk;
  // without the hold the LiDAR's correlated map errors make the filter sure of a bias that is
  // still off by the whole prior, and the first turn splits its correction wrongly. 0: off.
  double hold_accel_bias_until_turn_deg = 0.0;
  double rotation_scale_m = 10.0;
  // Position directions with less information than this many times what the planes' normal
  // errors alone would give follow the IMU too (Linearization::noise_information); 0: off.
  // Off: with a perfect IMU (the simulator's imu.enable_noise=false) 3 takes the campus walk's
  // LIO from 4.46 to 0.06 m ATE (the corridor's 600-2500 m^-2 along its axis is this noise
  // and dragged the velocity by 7 cm/s), but with the simulated IMU's noise and biases it
  // drops weak real information too and the unresolved accelerometer bias drifts instead
  // (seed 1: 0.35 -> 1.82 / 0.49 / 11 m for factors 3 / 1.5 / 1: README, campus row).
  double plane_noise_factor = 0.0;
  // A plane's fit error is shared by all points matched to it (true; see
  // Linearization::shared_group) or counted as independent noise per point (false, VoxelMap's
  // and FAST-LIVO2's model).
  bool shared_plane_errors = false;
  int threads = 2;                     // for the plane association (the costly part)
  void bind(ConfigSection& s);
};

// Throws livgo::Error naming the key for a value no update can use.
void validate(const PointToPlaneOptions& options);

// The weak-direction hysteresis (PointToPlaneOptions::weak_floor_hysteresis). It arms once
// the smoothed position information has reached the raised floor (a young map's first frames,
// weak because the map is, are left alone); armed, the raised floor holds from a frame below
// min_information until one at or above the raised floor.
struct WeakFloorState {
  bool armed = false;
  bool raised = false;
};
WeakFloorState next_weak_floor_state(const PointToPlaneOptions& options, WeakFloorState state,
                                     double smoothed_position_information);
double weak_direction_floor(const PointToPlaneOptions& options, const WeakFloorState& state);

// The hold of PointToPlaneOptions::hold_accel_bias_until_turn_deg: the heading reference is
// the body axis most nearly horizontal at the first update, projected onto the horizontal.
struct AccelBiasHold {
  bool has_reference = false;
  int axis = 0;                    // body axis whose heading is tracked
  Eigen::Vector3d heading{1, 0, 0};  // its horizontal direction at the reference, unit, in G
  bool turned = false;             // the heading has left the band once: no more hold
};
AccelBiasHold next_accel_bias_hold(const PointToPlaneOptions& options, AccelBiasHold hold,
                                   const Eigen::Matrix3d& G_R_I, const Eigen::Vector3d& gravity);
inline bool holds_accel_bias(const PointToPlaneOptions& options, const AccelBiasHold& hold) {
  return options.hold_accel_bias_until_turn_deg > 0.0 && !hold.turned;
}

// Adds one row's share of Linearization::noise_information over the model's columns
// (rotation, position[, map offset]): the information its plane's normal error alone gives.
void add_plane_noise_information(const Eigen::Matrix3d& normal_covariance, double variance,
                                 bool with_map_offset, Eigen::MatrixXd& information);

class PointToPlaneModel : public esikf::MeasurementModel {
 public:
  // points_imu: undistorted points in the IMU frame at scan end, cov_imu their covariance in
  // that frame. The prior covariance widens the matching gate by the pose uncertainty.
  // estimate_map_offset: the rows also touch the map-offset columns (once the offset is a
  // state: after the georeference, or in a LIO run with lio_map_offset); otherwise the offset
  // is a constant of the model.
  PointToPlaneModel(const VoxelMap& map, const std::vector<Eigen::Vector3d>& points_imu,
                    const std::vector<Eigen::Matrix3d>& cov_imu, const esikf::Covariance& prior,
                    const PointToPlaneOptions& options, bool estimate_map_offset = false);

  bool linearize(const esikf::State& x, bool reassociate, esikf::Linearization& out) override;

  size_t matched() const { return matches_.size(); }
  // Leave the accelerometer bias's horizontal part (perpendicular to the iterate's gravity)
  // to the prior (PointToPlaneOptions::hold_accel_bias_until_turn_deg).
  void hold_horizontal_accel_bias(bool hold) { hold_accel_bias_ = hold; }

 private:
  // The map is not modified during an update, so a match keeps its plane by address.
  struct Match {
    size_t point;
    const PlaneFit* plane;
  };
  void associate(const esikf::State& x);

  const VoxelMap& map_;
  const std::vector<Eigen::Vector3d>& points_;
  const std::vector<Eigen::Matrix3d>& covariances_;
  Eigen::Matrix3d prior_rot_cov_, prior_pos_cov_;
  PointToPlaneOptions options_;
  bool estimate_map_offset_;
  bool hold_accel_bias_ = false;
  std::vector<Match> matches_;
};

// Point covariance of every point, in the IMU frame: range/bearing noise in the LiDAR frame
// rotated by the extrinsic rotation.
std::vector<Eigen::Matrix3d> imu_frame_covariances(const std::vector<Eigen::Vector3d>& lidar_points,
                                                   const Eigen::Matrix3d& imu_R_lidar,
                                                   const PointToPlaneOptions& options);

}  // namespace livgo::lidar
