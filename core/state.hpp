#pragma once
// Poses and the estimator's navigation state as plain values, for outputs and tests. The
// filter's own manifold type lives in estimator/esikf; this is what leaves it.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/gnss.hpp"
#include "core/time.hpp"

namespace livgo {

// Pose of the IMU (body) frame I in a world frame W: x_W = R * x_I + p.
struct Pose {
  Time t;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();

  Eigen::Isometry3d isometry() const;
};

// The FAST-LIVGO state x = [R p v bg ba g gamma c*dt_r(4) c*dt_dot], plus livgo's map offset m;
// error-state dimension 26 (gravity lives on S2 and has 2 degrees of freedom).
struct NavState {
  Time t;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // G_R_I
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // G_p_I, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // G_v_I, m/s
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // m/s^2
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};              // G_g, m/s^2
  double inverse_exposure = 1.0;                         // gamma (visual photometric model)
  // Receiver clock bias times c, per ClockSystem (GPS, BeiDou, Galileo, GLONASS), m.
  Eigen::Matrix<double, kNumClockSystems, 1> clock_bias_m =
      Eigen::Matrix<double, kNumClockSystems, 1>::Zero();
  double clock_drift_mps = 0.0;  // receiver clock drift times c, m/s
  // Where the LiDAR map's frame M sits in G: x_G = x_M + map_offset, m. The map is built by the
  // state itself, so the LiDAR observes p - map_offset, not p; the GNSS observes p. Zero and
  // fixed until the GNSS georeference (see ProcessNoise::map_offset_walk_*).
  Eigen::Vector3d map_offset = Eigen::Vector3d::Zero();

  static constexpr int kErrorDim = 26;

  Pose pose() const { return Pose{t, R, p}; }
};

}  // namespace livgo
