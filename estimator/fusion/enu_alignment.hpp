#pragma once
// Least-squares alignment of the LIVO frame G to ENU with the GNSS lever arm (paper,
// "Spatial Alignment"): for each synchronised epoch k
//
//   E_p_r,k = E_R_G (G_p_I,k + G_R_I,k I_t_r) + E_p_G
//
// G is gravity-aligned up to the estimated gravity direction, so E_R_G is the rotation taking
// G's gravity onto ENU's down followed by a yaw: four pose unknowns (yaw, E_p_G) and the lever
// arm I_t_r, which has a prior (the rig's guess) because straight-line motion does not
// observe it. Gauss-Newton from a 2D Kabsch yaw; weighted by each epoch's position covariance.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::fusion {

struct AlignmentSample {
  Eigen::Matrix3d G_R_I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d G_p_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d E_p_r = Eigen::Vector3d::Zero();            // antenna in ENU (GNSS)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of E_p_r, m^2
};

// YAML section `gnss_alignment`.
struct AlignmentOptions {
  int min_samples = 50;
  double min_path_m = 15.0;        // horizontal extent of the LIVO path: yaw needs motion
  double lever_arm_sigma_m = 0.5;  // prior around the rig's guess
  // false: the rig's guess is used as is. Off by default: on the simulator's logs (guesses
  // 5-7 cm off) the estimate from SPP-grade GNSS positions came out 0.3-0.5 m off, the
  // along-track and vertical components being nearly indistinguishable from yaw and height.
  bool estimate_lever_arm = false;
  int max_iterations = 20;
  // Samples whose residual exceeds this many sigmas after a first fit are dropped, once.
  double outlier_sigmas = 4.0;
  // G's level is the filter's gravity, which straight flight cannot tell from an accelerometer
  // bias: on the simulated UAV circuit it was 4 mrad off the map's level for the first 1.1 km
  // (4 m of height at its end). > 0: after the yaw fit, a tilt correction about ENU east and
  // north is estimated from the positions too, with this prior sigma around the gravity's
  // level (rad); the positions decide it only over long paths (1 m over 1 km: 1 mrad).
  // 0: the gravity's level as is.
  double tilt_sigma_rad = 0.0;
  void bind(ConfigSection& s);
};

struct AlignmentResult {
  bool ok = false;
  std::string reason;
  Eigen::Matrix3d E_R_G = Eigen::Matrix3d::Identity();
  Eigen::Vector3d E_p_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();  // I_t_r
  double yaw_rad = 0.0;
  // Small rotation about ENU east and north applied after the yaw (tilt_sigma_rad):
  // E_R_G = Exp(tilt_correction, 0) Rz(yaw) tilt(gravity), and its sigma.
  Eigen::Vector2d tilt_correction_rad = Eigen::Vector2d::Zero();
  Eigen::Vector2d tilt_correction_sigma_rad = Eigen::Vector2d::Zero();
  // E_R_G for another gravity estimate, with this alignment's yaw and tilt correction:
  // heading_rotation() * tilt_to_enu(gravity_G).
  Eigen::Matrix3d rotation_for_gravity(const Eigen::Vector3d& gravity_G) const;
  // The part of E_R_G that does not depend on the gravity: the tilt correction times Rz(yaw).
  Eigen::Matrix3d heading_rotation() const;
  // Of [yaw, E_p_G (3), lever arm (3)] from the weighted normal equations (scaled by the
  // residual's variance factor when above 1); of the yaw fit, before any tilt correction
  // (whose own sigma is above; it moves E_p_G too).
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Zero();
  double rms_m = 0.0;  // 3D residual RMS over the samples kept
  int samples = 0;     // kept
  int outliers = 0;
};

// The rotation taking `gravity_G` (the filter's gravity in G) onto (0, 0, -|g|) with no yaw of
// its own (the shortest arc).
Eigen::Matrix3d tilt_to_enu(const Eigen::Vector3d& gravity_G);

// Residual of one sample, E_p_r - prediction, and its Jacobian over
// [yaw, E_p_G, lever arm] (for the numerical-derivative test).
Eigen::Vector3d alignment_residual(const AlignmentSample& s, const Eigen::Matrix3d& tilt,
                                   double yaw, const Eigen::Vector3d& E_p_G,
                                   const Eigen::Vector3d& lever_arm,
                                   Eigen::Matrix<double, 3, 7>* jacobian = nullptr);

// E_p_r minus the antenna position `a` predicts for the sample's pose (the fit's residual at its
// solution, for the samples it was solved from).
Eigen::Vector3d alignment_misfit(const AlignmentResult& a, const AlignmentSample& s);

AlignmentResult align_to_enu(const std::vector<AlignmentSample>& samples,
                             const Eigen::Vector3d& gravity_G,
                             const Eigen::Vector3d& lever_arm_guess,
                             const AlignmentOptions& options);

// The filter's state just after the georeference. The alignment absorbed the odometry's
// accumulated position error (in a weakly constrained start, metres of dead reckoning), so
// what the state's position is uncertain by in ENU is now the alignment's misfit (rms_m), not
// correlated with its velocity or attitude errors: the position's rows and columns of P are
// replaced by that. Then the position is updated with `fix`, the newest GNSS-only position:
// the least-squares fit is worst at the ends of its window, where the state is. The misfit of
// `fix` is an offset that also holds for x a few tens of milliseconds away. A fix beyond the
// 0.999 chi-square bound of its innovation is not used (the covariance is still replaced).
// with_map_offset: that misfit is the LiDAR map's too (the map was built by the state), so the
// map offset gets the same covariance, fully correlated with the position's: the fix moves
// state and map together and leaves p - m, what the LiDAR sees, alone.
// Returns the position correction the state got, in G.
Eigen::Vector3d condition_on_fix(const AlignmentResult& alignment, const AlignmentSample& fix,
                                 esikf::State& x, esikf::Covariance& P,
                                 bool with_map_offset = false);

}  // namespace livgo::fusion
