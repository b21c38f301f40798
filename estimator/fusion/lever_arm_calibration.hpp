#pragma once
// The GNSS antenna's lever arm from velocities. The Doppler velocity is the antenna's,
//
//   E_v_r = E_v_I + E_R_G G_R_I hat(omega) I_t_r,
//
// so wherever the body turns, the lever arm shows as a velocity in the turn's plane (a
// 0.5 m arm at 0.3 rad/s: 0.15 m/s), against the Doppler's centimetre per second. Positions
// hardly see it (SPP-grade metres; the alignment's estimate came out 0.3-0.5 m off, see
// AlignmentOptions::estimate_lever_arm). The LIVO side is the velocity change the IMU alone
// integrated (LivoSample::imu_velocity_gain: no GNSS row in it, which the fused velocity has,
// fitted with the lever arm in use), so the GNSS-minus-LIVO difference and the regressors are
// high-passed (minus their moving average over +- a few seconds, over the GNSS samples) to
// drop what that integration drifts by; the fit is linear in the lever arm. Directions the
// motion does not turn about (a car's vertical arm: it hardly rolls or pitches) stay at the
// prior, and the covariance says so.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "estimator/fusion/time_calibration.hpp"

namespace livgo::fusion {

// YAML section `gnss.lever_arm_calibration`.
struct LeverArmCalibrationOptions {
  bool enable = true;                   // estimate (and report in georef.json)
  // Use the estimate in the updates and the alignment from each refinement on, per axis where
  // its sigma is below `apply_max_sigma_m` (the others keep the guess: a car's vertical arm).
  // Off: the rig's guess throughout, the estimate only reported.
  bool apply = false;
  double apply_max_sigma_m = 0.03;
  // Longer than the time calibration's 2 s: a steady turn's lever velocity lasts as long as the
  // turn (a car's few seconds, the simulated UAV's 10 s) and a short window removes it too.
  double high_pass_half_window_s = 5.0;
  // Around the rig's guess (a tape measure's, to 10 cm): what the motion does not observe stays
  // near it. The urban drive's vertical arm (it hardly rolls) went 0.44 m off with 0.5.
  double prior_sigma_m = 0.1;
  // In a turn at constant speed a time offset error tau adds a velocity a tau along the
  // centripetal acceleration a = omega x v, across the body like a fore-aft lever arm's
  // omega x l: 2.3 ms at 10 m/s is 2.3 cm of arm. The fit carries tau as a fourth unknown
  // with this prior (speed changes in and out of turns tell them apart).
  double time_offset_sigma_s = 0.01;
  void bind(ConfigSection& s);
};

// One LIVO sample, in ENU, at its LIVO time.
struct LeverArmLivoSample {
  double t_s = 0.0;
  Eigen::Vector3d imu_velocity_enu = Eigen::Vector3d::Zero();  // E_R_G imu_velocity_gain
  // E_R_G G_R_I hat(omega): the antenna's velocity over the IMU's per metre of lever arm.
  Eigen::Matrix3d rate_matrix_enu = Eigen::Matrix3d::Zero();
  // The same from other gyro samples (LivoSample::omega_instrument): the fit's instrument.
  Eigen::Matrix3d instrument_matrix_enu = Eigen::Matrix3d::Zero();
};

struct LeverArmEstimate {
  bool ok = false;
  std::string reason;
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // with the prior
  double rms_mps = 0.0;  // residual of the high-passed velocities
  // The time offset error fitted alongside: a GNSS velocity placed at LIVO time t is the
  // motion's at t + this (the true offset is the one in use minus this).
  double time_offset_residual_s = 0.0;
  double time_offset_residual_sigma_s = 0.0;
  int samples = 0;       // GNSS velocities used, over every add()
};

// Normal equations of the fit, accumulated over the run: the lever arm is constant, so every
// stretch of turning adds to what is known of it. An instrumental-variable fit: the rows' rate
// matrix carries the gyro's noise, which least squares would read as a rate that made no
// velocity (a slope drawn toward zero, wholly so on an axis the motion does not turn about);
// the instrument, the rate from other gyro samples, has independent noise, so Z'A holds the
// motion's rates only.
class LeverArmCalibration {
 public:
  explicit LeverArmCalibration(LeverArmCalibrationOptions options) : options_(options) {}

  // Adds the GNSS velocities (`gnss`, ENU, each at its LIVO time: the time offset removed)
  // whose time is in (from_s, to_s]. The fit's rows (at the GNSS velocities inside the LIVO
  // span) are high-passed over their whole span first, so pass enough context around the
  // interval; rows without a full window on either side are skipped. Each series in
  // increasing time. Returns how many were added.
  int add(const std::vector<LeverArmLivoSample>& livo, const std::vector<VelocitySample>& gnss,
          double from_s, double to_s);

  // The estimate with the prior `guess` (options.prior_sigma_m per axis).
  LeverArmEstimate estimate(const Eigen::Vector3d& guess) const;

 private:
  using Matrix4 = Eigen::Matrix4d;
  using Vector4 = Eigen::Vector4d;
  LeverArmCalibrationOptions options_;
  // Unknowns: lever arm (3), residual time offset. A: the regressors, Z: the instrument.
  Matrix4 AtA_ = Matrix4::Zero();
  Vector4 Atb_ = Vector4::Zero();
  Matrix4 ZtA_ = Matrix4::Zero();
  Matrix4 ZtZ_ = Matrix4::Zero();
  Vector4 Ztb_ = Vector4::Zero();
  double btb_ = 0.0;
  int samples_ = 0;
};

}  // namespace livgo::fusion
