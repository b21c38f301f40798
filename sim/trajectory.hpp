#pragma once
// The simulator's ground-truth motion: the IMU (body) frame I in the world frame W, which is ENU
// at the scenario's geodetic origin (x east, y north, z up). Everything a sensor model needs
// is exact: position, velocity, acceleration, attitude and body angular rate at any time.
#include <Eigen/Core>

namespace livgo::sim {

struct KinematicState {
  double t = 0.0;                                   // seconds since the scenario start
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // W_p_I, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // W_v_I, m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();      // W_a_I (kinematic, no gravity), m/s^2
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // W_R_I
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // angular rate in I, rad/s
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // Valid for t in [0, duration()]; outside, implementations clamp to the ends (at rest).
  virtual KinematicState at(double t) const = 0;
  virtual double duration() const = 0;
};

}  // namespace livgo::sim
