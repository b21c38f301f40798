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
  void bind(ConfigSection& s);
};

struct TimeOffsetEstimate {
  bool ok = false;
  std::string reason;        // why not ok (too short, too little speed variation, misfit)
  double offset_s = 0.0;     // refined
  double dtw_offset_s = 0.0; // median along the DTW path, before refinement
  double rms_mps = 0.0;      // speed misfit at offset_s over the matched samples
  int samples = 0;           // GNSS samples inside the LIVO span at offset_s
};

// `livo` and `gnss` must be in increasing time. LIVO speeds are linearly interpolated.
TimeOffsetEstimate estimate_time_offset(const std::vector<SpeedSample>& livo,
                                        const std::vector<SpeedSample>& gnss,
                                        const TimeCalibrationOptions& options);

// RMS of GNSS speed minus the interpolated LIVO speed at t - offset_s, over the GNSS samples
// inside the LIVO span (the refinement's objective); infinity when none is inside.
double speed_misfit_mps(const std::vector<SpeedSample>& livo, const std::vector<SpeedSample>& gnss,
                        double offset_s);

}  // namespace livgo::fusion
