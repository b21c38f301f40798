#pragma once
// Motion compensation of a scan: each return is moved to the IMU frame at scan end, using the
// IMU states the propagation passed through during the sweep (backward propagation from the
// scan-end state, as FAST-LIO does).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/time.hpp"
#include "estimator/lidar/preprocess.hpp"

namespace livgo::lidar {

// The IMU state at the start of one propagation step and the (bias-corrected) motion during
// the step, so a pose can be interpolated anywhere inside it.
struct MotionSample {
  Time t;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // G_R_I
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_world = Eigen::Vector3d::Zero();  // including gravity
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();         // body rate, bias removed
};

// Returns the points in the IMU frame at `end_time`. `motion` is time-ordered and covers the
// sweep (points before its first sample are extrapolated from it); `end_R`, `end_p` is the
// pose at end_time.
std::vector<Eigen::Vector3d> undistort(const std::vector<ScanPoint>& points, Time scan_start,
                                       const std::vector<MotionSample>& motion,
                                       const Eigen::Matrix3d& end_R, const Eigen::Vector3d& end_p,
                                       const Eigen::Isometry3d& imu_T_lidar);

}  // namespace livgo::lidar
