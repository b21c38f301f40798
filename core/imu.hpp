#pragma once
#include <Eigen/Core>

#include "core/time.hpp"

namespace livgo {

// One IMU sample in the IMU (body) frame I, SI units: rad/s and m/s^2 (ingest converts g).
struct ImuSample {
  Time t;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

}  // namespace livgo
