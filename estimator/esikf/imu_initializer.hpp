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
  // ... or below this multiple of the spread the rig's white noise (RigImu's densities at the
  // window's sample rate) makes at rest. The fixed limits alone sat at the noise itself for the
  // simulator's IMU (0.002 m/s^2/sqrt(Hz) at 200 Hz spreads 0.049 m/s^2 over three axes): a
  // still start was called static or moving by the draw, and the UAV flight of seed 2, called
  // moving, took its gravity from an accelerating window and its odometry diverged.
  double static_noise_multiple = 1.5;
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

// White noise densities of the IMU (as in RigImu): what a static window's spread is made of.
struct ImuWhiteNoise {
  double gyro_radps_per_sqrt_hz = 0.0;
  double accel_mps2_per_sqrt_hz = 0.0;
};

class ImuInitializer {
 public:
  explicit ImuInitializer(ImuInitOptions options, ImuWhiteNoise noise = {})
      : options_(options), noise_(noise) {}
  // Adds a sample; returns the initial state (at the last sample's time) once the window is
  // full. Samples with non-finite values are ignored.
  std::optional<ImuInitResult> add(const ImuSample& sample);
  void reset() { samples_.clear(); }
  size_t sample_count() const { return samples_.size(); }

 private:
  // Initial state from samples_[0, count).
  ImuInitResult initialise(size_t count) const;

  ImuInitOptions options_;
  ImuWhiteNoise noise_;
  std::vector<ImuSample> samples_;
};

}  // namespace livgo::esikf
