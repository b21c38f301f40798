#pragma once
// IMU propagation of the ESIKF: mid-point integration of the nominal state between two IMU
// samples, and the analytic error-state transition F and process noise Q.
#include "core/config.hpp"
#include "core/imu.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::esikf {

// Continuous-time noise densities (one sigma). The IMU values come from the rig's datasheet
// figures (rig.imu) scaled by PropagationOptions.
struct ProcessNoise {
  double gyro = 2.4e-4;             // rad/s/sqrt(Hz)
  double accel = 2.0e-3;            // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 1e-5;     // rad/s^2/sqrt(Hz)
  double accel_bias_walk = 2e-4;    // m/s^3/sqrt(Hz)
  double exposure_walk = 1e-3;      // 1/sqrt(s)
  double clock_bias_walk = 0.1;     // m/sqrt(s), on top of the drift model
  double clock_drift_walk = 0.1;    // m/s/sqrt(s)
  // How fast the LiDAR map's frame drifts from G (NavState::map_offset), m/sqrt(s). Zero keeps
  // the offset fixed (LIO only, and before the georeference): the map then is G.
  double map_offset_walk_horizontal = 0.0;
  double map_offset_walk_vertical = 0.0;
};

// YAML section `propagation`.
struct PropagationOptions {
  // Datasheet densities are a lower bound: vibration, scale-factor and integration errors
  // are not in them. Real rigs need a larger factor than the simulator.
  double gyro_noise_scale = 3.0;
  double accel_noise_scale = 3.0;
  double bias_walk_scale = 1.0;
  double exposure_walk = 1e-3;
  double clock_bias_walk_m = 0.1;
  double clock_drift_walk_mps = 0.1;
  void bind(ConfigSection& s);
};

// The linearised transition of one IMU step: dx1 = F dx0 + w, w ~ N(0, Q).
struct ImuTransition {
  Covariance F = Covariance::Identity();
  Covariance Q = Covariance::Zero();
};

// Nominal state after dt seconds with the mean body rate and specific force of the step
// (bias not yet removed). Rotation at mid-step turns the specific force into G.
State integrate_imu(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                    double dt);
ImuTransition imu_transition(const State& x, const Eigen::Vector3d& gyro,
                             const Eigen::Vector3d& accel, double dt, const ProcessNoise& noise);

// Propagates state and covariance from sample a to sample b (b.t > a.t) with their mean, and
// the cross-covariance of a consider block (consider.cross = F consider.cross) when given,
// and accumulates the transition (*transition = F *transition) when given (the smoother's).
void propagate(State& x, Covariance& P, const ImuSample& a, const ImuSample& b,
               const ProcessNoise& noise, ConsiderBlock* consider = nullptr,
               Covariance* transition = nullptr);

ProcessNoise make_process_noise(const PropagationOptions& options, double gyro_density,
                                double accel_density, double gyro_bias_walk,
                                double accel_bias_walk);

}  // namespace livgo::esikf
