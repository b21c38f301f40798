#pragma once
// GNSS-to-LIVO time offset from speed sequences (paper, "Temporal Calibration via DTW"). Speed
// is rotation-invariant, so the LIVO speed (in G) and the GNSS Doppler speed (in ECEF) can be
// compared before the frames are aligned. Dynamic time warping (banded, open begin and end)
// matches the GNSS sequence against the LIVO sequence resampled on a fine grid; the offset is
// the median time difference along the warping path, then refined to below the grid step by
// minimising the squared speed differences over a small window around it.
//
// Convention: offset = t_gnss - t_livo for the same instant (the simulator's
// gnss_time_offset_s): a GNSS epoch tagged t_g happened at LIVO time t_g - offset.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace livgo::fusion {

struct SpeedSample {
  double t_s = 0.0;  // seconds on the sequence's own clock (any common origin)
  double speed_mps = 0.0;
};

// YAML section `gnss_time_calibration`.
struct TimeCalibrationOptions {
  double max_offset_s = 1.0;    // search band: |offset| below this
  double grid_s = 0.005;        // LIVO resampling step
  double min_span_s = 10.0;     // GNSS samples must cover at least this much time
  double min_speed_range_mps = 0.5;  // max - min GNSS speed: a constant speed has no timing
  double refine_window_s = 0.05;     // +- around the DTW offset for the refinement
  double max_rms_mps = 0.5;     // speed misfit at the refined offset above this: not trusted
  // Velocity refinement (after the alignment): +- around the offset in use, and the largest
  // standard error of an offset it hands back (straight lines at constant velocity time
  // nothing; turns and speed changes do).
  double velocity_window_s = 0.1;
  double max_velocity_sigma_s = 0.004;
  // The velocity fit's LIVO side: the odometry's velocity lags the motion while the LIO starts,
  // and after the georeference it is partly the Doppler rows' own (read at the offset in use,
  // so a fit against it is pulled toward that offset). With this > 0 the fit takes the IMU's
  // own velocity changes instead, the GNSS-minus-LIVO difference high-passed: minus its moving
  // average over +- this many seconds (what the integrated accelerometer bias and attitude
  // errors add varies slowly). 0: the odometry's (fused) velocity.
  double imu_high_pass_half_window_s = 2.0;
  // At the bootstrap: how long after the first speed DTW the georeference waits for the
  // velocity fit (turns, speed changes) before it starts on the speed DTW's offset alone. A
  // wrong offset at the georeference pairs every bootstrap fix with the pose of another
  // instant (a UAV at 20 m/s: 0.5 m per 27 ms) and the alignment lays the map down there.
  double wait_for_velocity_s = 30.0;
  // After that wait, a velocity fit with an interior minimum and a standard error up to this
  // is taken over the speed DTW, whose error nothing measures (a flight starting at cruise:
  // speed changes of tenths of m/s, the odometry's own speed error about as large).
  double max_velocity_sigma_after_wait_s = 0.05;
  // Whether the velocity fit takes the IMU's own velocity changes (imu_high_pass_half_window_s).
  bool fits_imu_velocity() const { return imu_high_pass_half_window_s > 0.0; }
  void bind(ConfigSection& s);
};

// A velocity in a common frame (ENU: GNSS Doppler velocity, and LIVO's once E_R_G is known).
struct VelocitySample {
  double t_s = 0.0;
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

struct TimeOffsetEstimate {
  bool ok = false;
  std::string reason;        // why not ok (too short, too little speed variation, misfit)
  double offset_s = 0.0;     // refined
  double dtw_offset_s = 0.0; // median along the DTW path (velocity: the offset it started from)
  double rms_mps = 0.0;      // speed misfit at offset_s over the matched samples
  int samples = 0;           // GNSS samples inside the LIVO span at offset_s
  // Which fit gave offset_s. By a velocity fit rms_mps is the velocity misfit, and sigma_s the
  // standard error of offset_s from the misfit's curvature (0 for the speed DTW, which has none).
  enum class Method { speed_dtw, velocity, imu_velocity_change };
  Method method = Method::speed_dtw;
  double sigma_s = 0.0;
  bool at_search_edge = false;  // the misfit still fell at the edge of the searched offsets
};

// For reports: "speed DTW", "velocity", "IMU velocity change".
const char* to_string(TimeOffsetEstimate::Method method);

// `livo` and `gnss` must be in increasing time. LIVO speeds are linearly interpolated.
TimeOffsetEstimate estimate_time_offset(const std::vector<SpeedSample>& livo,
                                        const std::vector<SpeedSample>& gnss,
                                        const TimeCalibrationOptions& options);

// The offset near `initial_s` that best matches the velocity vectors: a least-squares fit of
// GNSS velocity against the interpolated LIVO velocity at t - offset, within
// +- velocity_window_s. Speed alone cannot time a constant-speed turn (a UAV's racetrack); the
// direction of the velocity can. ok only when the standard error is below max_velocity_sigma_s
// and the minimum is inside the window.
TimeOffsetEstimate refine_time_offset_by_velocity(const std::vector<VelocitySample>& livo,
                                                  const std::vector<VelocitySample>& gnss,
                                                  double initial_s,
                                                  const TimeCalibrationOptions& options);

// The velocity fit as the fusion runs it: `livo` holds the IMU's own velocity changes when
// options.fits_imu_velocity() (the velocity difference at each GNSS sample is then high-passed
// over the GNSS samples before it is squared, and the method says so), the odometry's
// velocity otherwise (refine_time_offset_by_velocity as it is).
TimeOffsetEstimate refine_time_offset(const std::vector<VelocitySample>& livo,
                                      const std::vector<VelocitySample>& gnss, double initial_s,
                                      const TimeCalibrationOptions& options);

// The series minus its centred moving average over +- half_window_s, at the samples whose
// window lies inside the series (the others are dropped). Removes what varies slowly (an
// integrated accelerometer bias, a constant velocity error). Filter a difference of two
// series at common samples, not each series on its own: across a gap the window's mean is
// not at its centre, and a moving series' mean then differs from its value there by the
// slope times the shift. `s` in increasing time.
std::vector<VelocitySample> high_pass(const std::vector<VelocitySample>& s, double half_window_s);

// RMS of GNSS speed minus the interpolated LIVO speed at t - offset_s, over the GNSS samples
// inside the LIVO span (the refinement's objective); infinity when none is inside.
double speed_misfit_mps(const std::vector<SpeedSample>& livo, const std::vector<SpeedSample>& gnss,
                        double offset_s);

}  // namespace livgo::fusion
