#include "estimator/esikf/imu_propagation.hpp"

#include "core/lie.hpp"

namespace livgo::esikf {

void PropagationOptions::bind(ConfigSection& s) {
  s.field("gyro_noise_scale", gyro_noise_scale, "factor on rig.imu.gyro_noise");
  s.field("accel_noise_scale", accel_noise_scale, "factor on rig.imu.accel_noise");
  s.field("bias_walk_scale", bias_walk_scale, "factor on rig.imu.*_bias_walk");
  s.field("exposure_walk", exposure_walk, "inverse-exposure random walk, 1/sqrt(s)");
  s.field("clock_bias_walk_m", clock_bias_walk_m, "receiver clock bias random walk, m/sqrt(s)");
  s.field("clock_drift_walk_mps", clock_drift_walk_mps,
          "receiver clock drift random walk, m/s/sqrt(s)");
}

ProcessNoise make_process_noise(const PropagationOptions& options, double gyro_density,
                                double accel_density, double gyro_bias_walk,
                                double accel_bias_walk) {
  ProcessNoise n;
  n.gyro = gyro_density * options.gyro_noise_scale;
  n.accel = accel_density * options.accel_noise_scale;
  n.gyro_bias_walk = gyro_bias_walk * options.bias_walk_scale;
  n.accel_bias_walk = accel_bias_walk * options.bias_walk_scale;
  n.exposure_walk = options.exposure_walk;
  n.clock_bias_walk = options.clock_bias_walk_m;
  n.clock_drift_walk = options.clock_drift_walk_mps;
  return n;
}

State integrate_imu(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                    double dt) {
  const Eigen::Vector3d phi = (gyro - x.gyro_bias) * dt;
  const Eigen::Matrix3d R_mid = x.R * so3::exp(0.5 * phi);
  const Eigen::Vector3d a_world = R_mid * (accel - x.accel_bias) + x.gravity;
  State y = x;
  y.R = normalize_rotation(x.R * so3::exp(phi));
  y.p = x.p + x.v * dt + 0.5 * a_world * dt * dt;
  y.v = x.v + a_world * dt;
  y.clock_bias_m = x.clock_bias_m.array() + x.clock_drift_mps * dt;
  return y;
}

ImuTransition imu_transition(const State& x, const Eigen::Vector3d& gyro,
                             const Eigen::Vector3d& accel, double dt, const ProcessNoise& noise) {
  const Eigen::Vector3d phi = (gyro - x.gyro_bias) * dt;
  const Eigen::Vector3d a = accel - x.accel_bias;
  const Eigen::Matrix3d R_mid = x.R * so3::exp(0.5 * phi);
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();

  // Derivatives of the world acceleration R_mid a + g with respect to the error state.
  const Eigen::Matrix3d dA_drot = -R_mid * hat(a) * so3::exp(-0.5 * phi);
  const Eigen::Matrix3d dA_dbg = 0.5 * dt * R_mid * hat(a) * so3::right_jacobian(0.5 * phi);
  const Eigen::Matrix3d dA_dba = -R_mid;
  const Eigen::Matrix<double, 3, 2> dA_dg = -hat(x.gravity) * s2_basis(x.gravity);

  ImuTransition t;
  Covariance& F = t.F;
  F.block<3, 3>(idx::rot, idx::rot) = so3::exp(-phi);
  F.block<3, 3>(idx::rot, idx::gyro_bias) = -so3::right_jacobian(phi) * dt;

  const double h = 0.5 * dt * dt;
  F.block<3, 3>(idx::pos, idx::vel) = I3 * dt;
  F.block<3, 3>(idx::pos, idx::rot) = h * dA_drot;
  F.block<3, 3>(idx::pos, idx::gyro_bias) = h * dA_dbg;
  F.block<3, 3>(idx::pos, idx::accel_bias) = h * dA_dba;
  F.block<3, 2>(idx::pos, idx::gravity) = h * dA_dg;

  F.block<3, 3>(idx::vel, idx::rot) = dt * dA_drot;
  F.block<3, 3>(idx::vel, idx::gyro_bias) = dt * dA_dbg;
  F.block<3, 3>(idx::vel, idx::accel_bias) = dt * dA_dba;
  F.block<3, 2>(idx::vel, idx::gravity) = dt * dA_dg;

  F.block<kNumClockSystems, 1>(idx::clock, idx::drift).setConstant(dt);

  // White noise of the step: sample variance density^2 / dt, mapped through dt (and dt^2/2).
  Covariance& Q = t.Q;
  const Eigen::Matrix3d Jr = so3::right_jacobian(phi);
  Q.block<3, 3>(idx::rot, idx::rot) = noise.gyro * noise.gyro * dt * Jr * Jr.transpose();
  const double qa = noise.accel * noise.accel * dt;
  Q.block<3, 3>(idx::vel, idx::vel) = qa * I3;
  Q.block<3, 3>(idx::pos, idx::pos) = 0.25 * dt * dt * qa * I3;
  Q.block<3, 3>(idx::pos, idx::vel) = 0.5 * dt * qa * I3;
  Q.block<3, 3>(idx::vel, idx::pos) = 0.5 * dt * qa * I3;
  Q.block<3, 3>(idx::gyro_bias, idx::gyro_bias) =
      noise.gyro_bias_walk * noise.gyro_bias_walk * dt * I3;
  Q.block<3, 3>(idx::accel_bias, idx::accel_bias) =
      noise.accel_bias_walk * noise.accel_bias_walk * dt * I3;
  Q(idx::exposure, idx::exposure) = noise.exposure_walk * noise.exposure_walk * dt;
  Q.block<kNumClockSystems, kNumClockSystems>(idx::clock, idx::clock) =
      Eigen::Matrix<double, kNumClockSystems, kNumClockSystems>::Identity() *
      (noise.clock_bias_walk * noise.clock_bias_walk * dt);
  Q(idx::drift, idx::drift) = noise.clock_drift_walk * noise.clock_drift_walk * dt;
  const double qm_h = noise.map_offset_walk_horizontal * noise.map_offset_walk_horizontal * dt;
  Q(idx::map_offset, idx::map_offset) = qm_h;
  Q(idx::map_offset + 1, idx::map_offset + 1) = qm_h;
  Q(idx::map_offset + 2, idx::map_offset + 2) =
      noise.map_offset_walk_vertical * noise.map_offset_walk_vertical * dt;
  return t;
}

void propagate(State& x, Covariance& P, const ImuSample& a, const ImuSample& b,
               const ProcessNoise& noise, ConsiderBlock* consider, Covariance* transition) {
  const double dt = diff_seconds(b.t, a.t);
  if (!(dt > 0.0)) return;
  const Eigen::Vector3d gyro = 0.5 * (a.gyro + b.gyro);
  const Eigen::Vector3d accel = 0.5 * (a.accel + b.accel);
  const ImuTransition t = imu_transition(x, gyro, accel, dt, noise);
  x = integrate_imu(x, gyro, accel, dt);
  x.t = b.t;
  P = t.F * P * t.F.transpose() + t.Q;
  P = 0.5 * (P + P.transpose());
  if (consider && consider->size() > 0) consider->cross = t.F * consider->cross;
  if (transition) *transition = t.F * *transition;
}

}  // namespace livgo::esikf
