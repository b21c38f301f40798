#pragma once
// Initial state and covariance from the first IMU samples. A static start gives the gravity
// direction and the gyro bias; a moving start (vehicles already driving, flights) still gets
// the gravity direction from the mean specific force over the window (accelerations average
// out), zero gyro bias and a wide velocity prior that the first LiDAR updates resolve.
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/imu.hpp"
#include "estimator/esikf/state.hpp"

namespace livgo::esikf {

// YAML section `imu_init`.
struct ImuInitOptions {
  double window_s = 1.0;              // IMU time collected before initialising
  // A window that moves may still start still (a UAV on the runway, a walker who set off
  // early): its shortest static prefix tried is this long.
  double min_static_s = 0.1;
  double gravity_mps2 = 9.81;         // local gravity magnitude
  // Static when the gyro and accelerometer spread over the window stays below these.
  double static_gyro_std_radps = 0.02;
  double static_accel_std_mps2 = 0.05;  // a rig at rest: noise and tremor only
  // One-sigma priors.
  double attitude_sigma_rad = 0.02;     // roll/pitch from a static start
  double moving_attitude_sigma_rad = 0.1;
  double yaw_sigma_rad = 1e-3;          // the G frame's yaw is defined by the first pose
  double moving_velocity_sigma_mps = 10.0;
  double static_velocity_sigma_mps = 0.05;
  // A static start measures the gyro bias (the window mean) and defines G so that gravity is
  // -z up to the horizontal accelerometer bias over g (a few mrad): both priors are tight.
  // Wide ones let the first LiDAR frames, whose map is one or two scans and whose yaw and
  // horizontal position are weakly known, "explain" their errors as bias and gravity tilt: on
  // the simulator's UAV start that tilted gravity by 2 degrees in a second and the odometry
  // never recovered. Pinning gravity entirely is wrong too: the bias/tilt ambiguity of the
  // static window then resolves into a wrong accelerometer bias once the rig turns (campus:
  // ATE 3.0 m with 1e-5 rad, 0.76 m with 2e-3 rad).
  double static_gyro_bias_sigma_radps = 5e-4;
  double static_gravity_sigma_rad = 2e-3;
  // A moving start has neither: zero gyro bias, and gravity from the mean specific force,
  // which is off by the mean acceleration, so gravity stays free to tilt.
  double gyro_bias_sigma_radps = 0.01;
  double gravity_sigma_rad = 0.1;
  double accel_bias_sigma_mps2 = 0.01;
  double clock_bias_sigma_m = 1e3;
  double clock_drift_sigma_mps = 1e2;
  double exposure_sigma = 0.1;
  void bind(ConfigSection& s);
};

struct ImuInitResult {
  State state;
  Covariance covariance;
  bool static_start = false;
  std::string summary;  // for the log: what was found
  // The window's samples after the initial state's time (a static prefix was used): the
  // filter propagates through them.
  std::vector<ImuSample> later_samples;
  ImuSample sample_at_state;  // the window's sample at state.t (propagation starts from it)
};

class ImuInitializer {
 public:
  explicit ImuInitializer(ImuInitOptions options) : options_(options) {}
  // Adds a sample; returns the initial state (at the last sample's time) once the window is
  // full. Samples with non-finite values are ignored.
  std::optional<ImuInitResult> add(const ImuSample& sample);
  void reset() { samples_.clear(); }
  size_t sample_count() const { return samples_.size(); }

 private:
  // Initial state from samples_[0, count).
  ImuInitResult initialise(size_t count) const;

  ImuInitOptions options_;
  std::vector<ImuSample> samples_;
};

}  // namespace livgo::esikf
