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
  double gravity_mps2 = 9.81;         // local gravity magnitude
  // Static when the gyro and accelerometer spread over the window stays below these.
  double static_gyro_std_radps = 0.02;
  double static_accel_std_mps2 = 0.15;
  // One-sigma priors.
  double attitude_sigma_rad = 0.02;     // roll/pitch from a static start
  double moving_attitude_sigma_rad = 0.1;
  double yaw_sigma_rad = 1e-3;          // the G frame's yaw is defined by the first pose
  double moving_velocity_sigma_mps = 10.0;
  double static_velocity_sigma_mps = 0.05;
  double gyro_bias_sigma_radps = 0.01;
  double accel_bias_sigma_mps2 = 0.1;
  double gravity_sigma_rad = 0.02;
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
  ImuInitResult initialise() const;

  ImuInitOptions options_;
  std::vector<ImuSample> samples_;
};

}  // namespace livgo::esikf
