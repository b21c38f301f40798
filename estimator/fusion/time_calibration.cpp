#include "estimator/fusion/time_calibration.hpp"

#include "core/statistics.hpp"
#include "estimator/fusion/time_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace livgo::fusion {

void TimeCalibrationOptions::bind(ConfigSection& s) {
  s.field("max_offset_s", max_offset_s, "search band: |t_gnss - t_livo| below this");
  s.field("grid_s", grid_s, "LIVO speed resampling step for the DTW");
  s.field("min_span_s", min_span_s, "GNSS speeds must cover at least this much time");
  s.field("min_speed_range_mps", min_speed_range_mps,
          "max - min GNSS speed needed (a constant speed has no timing)");
  s.field("refine_window_s", refine_window_s, "+- around the DTW offset for the refinement");
  s.field("max_rms_mps", max_rms_mps, "speed misfit at the refined offset above this: not trusted");
  s.field("velocity_window_s", velocity_window_s,
          "+- around the offset in use for the velocity refinement, s");
  s.field("max_velocity_sigma_s", max_velocity_sigma_s,
          "the velocity refinement's offset is used when its standard error is below this, s");
  s.field("imu_high_pass_half_window_s", imu_high_pass_half_window_s,
          "time the GNSS by the IMU's own velocity changes, both high-passed over +- this "
          "(s), instead of the odometry's velocity; 0: the odometry's velocity");
  s.field("wait_for_velocity_s", wait_for_velocity_s,
          "bootstrap: wait this long after the first speed DTW for a velocity fit before "
          "georeferencing on the speed DTW alone, s");
  s.field("max_velocity_sigma_after_wait_s", max_velocity_sigma_after_wait_s,
          "after that wait: a velocity fit with a standard error up to this is taken over the "
          "speed DTW, s");
}

const char* to_string(TimeOffsetEstimate::Method method) {
  switch (method) {
    case TimeOffsetEstimate::Method::speed_dtw: return "speed DTW";
    case TimeOffsetEstimate::Method::velocity: return "velocity";
    case TimeOffsetEstimate::Method::imu_velocity_change: return "IMU velocity change";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format(const char* text, double a, double b) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer, text, a, b);
  return buffer;
}

// Linear interpolation of a sample's member, clamped to the end samples.
template <typename Sample, typename Value>
Value value_at(const std::vector<Sample>& s, double t, Value Sample::*value) {
  const auto hi = std::upper_bound(s.begin(), s.end(), t,
                                   [](double v, const Sample& x) { return v < x.t_s; });
  if (hi == s.begin()) return s.front().*value;
  if (hi == s.end()) return s.back().*value;
  const auto lo = hi - 1;
  const double w = (t - lo->t_s) / (hi->t_s - lo->t_s);
  return (*lo).*value + w * ((*hi).*value - (*lo).*value);
}

double speed_at(const std::vector<SpeedSample>& s, double t) {
  return value_at(s, t, &SpeedSample::speed_mps);
}

// Mean squared speed difference over the GNSS samples that land inside the LIVO span.
struct Misfit {
  double mse = kInf;
  int samples = 0;
};
Misfit misfit(const std::vector<SpeedSample>& livo, const std::vector<SpeedSample>& gnss,
              double offset) {
  double sum = 0.0;
  int n = 0;
  for (const SpeedSample& g : gnss) {
    const double t = g.t_s - offset;
    if (t < livo.front().t_s || t > livo.back().t_s) continue;
    const double d = g.speed_mps - speed_at(livo, t);
    sum += d * d;
    ++n;
  }
  return n > 0 ? Misfit{sum / n, n} : Misfit{};
}

// Minimum of f on [a, b]: a scan at `step` (f need not be unimodal there), then a
// golden-section search in the bracket around the best scan point.
template <typename F>
double minimize_on(double a, double b, double step, F f) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a) / step)));
  const double h = (b - a) / steps;
  double best = a, best_f = f(a);
  for (int k = 1; k <= steps; ++k) {
    const double v = f(a + k * h);
    if (v < best_f) {
      best = a + k * h;
      best_f = v;
    }
  }
  double lo = std::max(a, best - h), hi = std::min(b, best + h);
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  while (hi - lo > 1e-7) {
    if (f1 <= f2) {  // the minimum is in [lo, x2]
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - r * (hi - lo);
      f1 = f(x1);
    } else {  // in [x1, hi]
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + r * (hi - lo);
      f2 = f(x2);
    }
  }
  return f(0.5 * (lo + hi)) <= best_f ? 0.5 * (lo + hi) : best;
}

// Banded DTW: GNSS samples are rows (every one matched, in order), the LIVO grid t0 + j*step
// the columns, with open begin and end along the columns. Returns t_gnss - t_livo of every
// cell on the best path; empty when no path fits in the band.
std::vector<double> dtw_path_offsets(const std::vector<double>& grid, double t0, double step,
                                     const std::vector<SpeedSample>& gnss, double band) {
  // Only the band's columns [lo, hi] of each row are stored, rows one after the other.
  struct Row {
    long lo, hi;
    size_t start;
    double t, v;
  };
  std::vector<Row> rows;
  size_t cells = 0;
  const double last = static_cast<double>(grid.size() - 1);
  for (const SpeedSample& g : gnss) {
    const double lo = std::clamp(std::ceil((g.t_s - band - t0) / step - 1e-9), 0.0, last + 1);
    const double hi = std::clamp(std::floor((g.t_s + band - t0) / step + 1e-9), -1.0, last);
    // No LIVO time within the band: only GNSS samples beyond the LIVO span ends.
    if (lo > hi) continue;
    rows.push_back({static_cast<long>(lo), static_cast<long>(hi), cells, g.t_s, g.speed_mps});
    cells += static_cast<size_t>(hi - lo + 1);
  }
  if (rows.empty()) return {};

  std::vector<double> cost(cells, kInf);
  auto at = [&](size_t i, long j) {
    const Row& r = rows[i];
    return j < r.lo || j > r.hi ? kInf : cost[r.start + static_cast<size_t>(j - r.lo)];
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    for (long j = r.lo; j <= r.hi; ++j) {
      // Open begin: the first row starts fresh at any column.
      const double prev = i == 0 ? 0.0 : std::min({at(i - 1, j - 1), at(i, j - 1), at(i - 1, j)});
      cost[r.start + static_cast<size_t>(j - r.lo)] =
          std::abs(r.v - grid[static_cast<size_t>(j)]) + prev;
    }
  }

  // Open end: the cheapest column of the last row; then walk back along the cheapest steps.
  size_t i = rows.size() - 1;
  long j = rows[i].lo;
  for (long k = rows[i].lo; k <= rows[i].hi; ++k)
    if (at(i, k) < at(i, j)) j = k;
  if (!std::isfinite(at(i, j))) return {};  // a GNSS gap wider than the band
  std::vector<double> offsets;
  for (;;) {
    offsets.push_back(rows[i].t - (t0 + static_cast<double>(j) * step));
    if (i == 0) break;
    const double diagonal = at(i - 1, j - 1), up = at(i - 1, j), left = at(i, j - 1);
    if (diagonal <= up && diagonal <= left) {
      --i;
      --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
  }
  return offsets;
}


}  // namespace

TimeOffsetEstimate estimate_time_offset(const std::vector<SpeedSample>& livo,
                                        const std::vector<SpeedSample>& gnss,
                                        const TimeCalibrationOptions& o) {
  TimeOffsetEstimate e;
  if (!(o.grid_s > 0.0) || !(o.max_offset_s >= 0.0) || !(o.refine_window_s >= 0.0)) {
    e.reason = "invalid options: need grid_s > 0, max_offset_s >= 0, refine_window_s >= 0";
    return e;
  }
  if (livo.size() < 2 || gnss.empty()) {
    e.reason = "need >= 2 LIVO and >= 1 GNSS speeds, got " + std::to_string(livo.size()) +
               " and " + std::to_string(gnss.size());
    return e;
  }
  if (!increasing(livo) || !increasing(gnss)) {
    e.reason = increasing(livo) ? "GNSS speeds not in increasing time"
                                : "LIVO speeds not in increasing time";
    return e;
  }
  const double span = gnss.back().t_s - gnss.front().t_s;
  if (span < o.min_span_s) {
    e.reason = format("GNSS speeds span %.3g s, need %.3g s", span, o.min_span_s);
    return e;
  }
  const auto [slow, fast] = std::minmax_element(
      gnss.begin(), gnss.end(),
      [](const SpeedSample& a, const SpeedSample& b) { return a.speed_mps < b.speed_mps; });
  const double range = fast->speed_mps - slow->speed_mps;
  if (range < o.min_speed_range_mps) {
    e.reason = format("GNSS speed varies by %.3g m/s, need %.3g m/s (no timing in a constant speed)",
                      range, o.min_speed_range_mps);
    return e;
  }

  // Coarse: DTW against the LIVO speed on a fine uniform grid, over the part of the LIVO span
  // that some GNSS sample can reach within the band (keeps the grid small for long LIVO runs).
  const double t0 = std::max(livo.front().t_s, gnss.front().t_s - o.max_offset_s);
  const double t1 = std::min(livo.back().t_s, gnss.back().t_s + o.max_offset_s);
  std::vector<double> grid(t1 >= t0 ? static_cast<size_t>((t1 - t0) / o.grid_s) + 1 : 0);
  for (size_t k = 0; k < grid.size(); ++k)
    grid[k] = speed_at(livo, t0 + static_cast<double>(k) * o.grid_s);
  const std::vector<double> offsets =
      grid.empty() ? std::vector<double>{}
                   : dtw_path_offsets(grid, t0, o.grid_s, gnss, o.max_offset_s);
  if (offsets.empty()) {
    e.reason = format("no DTW match with |offset| <= %.3g s (times do not overlap, or a GNSS gap "
                      "wider than %.3g s)", o.max_offset_s, 2.0 * o.max_offset_s);
    return e;
  }
  // The median ignores the stretches where the path runs along one row or column.
  e.dtw_offset_s = median(offsets);

  // Fine: the misfit's minimum in a window around the DTW offset.
  const double a = std::max(e.dtw_offset_s - o.refine_window_s, -o.max_offset_s);
  const double b = std::min(e.dtw_offset_s + o.refine_window_s, o.max_offset_s);
  e.offset_s = minimize_on(a, b, o.grid_s, [&](double x) { return misfit(livo, gnss, x).mse; });

  const Misfit m = misfit(livo, gnss, e.offset_s);
  e.samples = m.samples;
  e.rms_mps = m.samples > 0 ? std::sqrt(m.mse) : 0.0;
  const double edge = 1e-6;
  if (m.samples == 0) {
    e.reason = "no GNSS speed inside the LIVO span at the refined offset";
  } else if (e.rms_mps > o.max_rms_mps) {
    e.reason = format("speed misfit %.3g m/s at the refined offset, above max_rms_mps %.3g",
                      e.rms_mps, o.max_rms_mps);
  } else if (b - a > 2 * edge && (e.offset_s - a < edge || b - e.offset_s < edge)) {
    // Still falling at the edge: the true offset lies outside the band (or the DTW was wrong).
    e.at_search_edge = true;
    e.reason = format("misfit smallest at the edge of the searched offsets [%.3g, %.3g] s", a, b);
  } else {
    e.ok = true;
  }
  return e;
}

namespace {

Eigen::Vector3d velocity_at(const std::vector<VelocitySample>& s, double t) {
  return value_at(s, t, &VelocitySample::velocity_mps);
}

// Mean squared velocity difference (all three components) over the GNSS samples inside the
// LIVO span. With half_window_s > 0 the difference is high-passed first, over those same
// samples: the GNSS series has gaps (epochs without a solution) and the LIVO series has none,
// so high-passing each on its own would take their moving means over different instants, and
// in a speed change that is a velocity error of the acceleration times the shift of the
// window's centre (0.5 m/s across a one-sided gap of 1 s at 0.5 m/s^2 on the urban drive).
Misfit velocity_misfit(const std::vector<VelocitySample>& livo,
                       const std::vector<VelocitySample>& gnss, double offset,
                       double half_window_s) {
  std::vector<VelocitySample> difference;
  difference.reserve(gnss.size());
  for (const VelocitySample& g : gnss) {
    const double t = g.t_s - offset;
    if (t < livo.front().t_s || t > livo.back().t_s) continue;
    difference.push_back({g.t_s, g.velocity_mps - velocity_at(livo, t)});
  }
  if (half_window_s > 0.0) difference = high_pass(difference, half_window_s);
  double sum = 0.0;
  for (const VelocitySample& d : difference) sum += d.velocity_mps.squaredNorm();
  const int n = static_cast<int>(difference.size());
  return n > 0 ? Misfit{sum / n, n} : Misfit{};
}

TimeOffsetEstimate refine_by_velocity(const std::vector<VelocitySample>& livo,
                                      const std::vector<VelocitySample>& gnss, double initial_s,
                                      const TimeCalibrationOptions& o, double half_window_s) {
  TimeOffsetEstimate e;
  e.method = TimeOffsetEstimate::Method::velocity;
  e.dtw_offset_s = initial_s;
  if (!(o.grid_s > 0.0) || !(o.velocity_window_s > 0.0)) {
    e.reason = "invalid options: need grid_s > 0, velocity_window_s > 0";
    return e;
  }
  if (livo.size() < 2 || gnss.size() < 3 || !increasing(livo) || !increasing(gnss)) {
    e.reason = "need >= 2 LIVO and >= 3 GNSS velocities, each in increasing time";
    return e;
  }
  auto mse = [&](double x) { return velocity_misfit(livo, gnss, x, half_window_s).mse; };
  const double a = initial_s - o.velocity_window_s, b = initial_s + o.velocity_window_s;
  e.offset_s = minimize_on(a, b, o.grid_s, mse);
  const Misfit m = velocity_misfit(livo, gnss, e.offset_s, half_window_s);
  e.samples = m.samples;
  if (m.samples < 3) {
    e.reason = "fewer than 3 GNSS velocities inside the LIVO span";
    return e;
  }
  e.rms_mps = std::sqrt(m.mse);
  // Gauss-Newton: J = N mse, J'' = 2 sum |dr/dt|^2 = N c, so var = sigma^2 / (N c / 2), with
  // sigma^2 = mse / 3 per component.
  const double h = o.grid_s;
  const double c = (mse(e.offset_s + h) - 2.0 * m.mse + mse(e.offset_s - h)) / (h * h);
  e.sigma_s = c > 0.0 && std::isfinite(c) ? std::sqrt(2.0 * m.mse / (3.0 * m.samples * c)) : kInf;
  const double edge = 1e-6;
  if (e.offset_s - a < edge || b - e.offset_s < edge) {
    e.at_search_edge = true;
    e.reason = format("velocity misfit smallest at the edge of the searched offsets [%.3g, %.3g] s",
                      a, b);
  } else if (!(e.sigma_s <= o.max_velocity_sigma_s)) {
    e.reason = format("offset standard error %.3g s above %.3g s (too little turning or speed "
                      "change in the window)", e.sigma_s, o.max_velocity_sigma_s);
  } else {
    e.ok = true;
  }
  return e;
}

}  // namespace

TimeOffsetEstimate refine_time_offset_by_velocity(const std::vector<VelocitySample>& livo,
                                                  const std::vector<VelocitySample>& gnss,
                                                  double initial_s,
                                                  const TimeCalibrationOptions& o) {
  return refine_by_velocity(livo, gnss, initial_s, o, 0.0);
}

std::vector<VelocitySample> high_pass(const std::vector<VelocitySample>& s, double half_window_s) {
  return subtract_moving_mean(s, half_window_s, &VelocitySample::velocity_mps);
}

TimeOffsetEstimate refine_time_offset(const std::vector<VelocitySample>& livo,
                                      const std::vector<VelocitySample>& gnss, double initial_s,
                                      const TimeCalibrationOptions& o) {
  if (!o.fits_imu_velocity()) return refine_time_offset_by_velocity(livo, gnss, initial_s, o);
  TimeOffsetEstimate e =
      refine_by_velocity(livo, gnss, initial_s, o, o.imu_high_pass_half_window_s);
  e.method = TimeOffsetEstimate::Method::imu_velocity_change;
  return e;
}

double speed_misfit_mps(const std::vector<SpeedSample>& livo, const std::vector<SpeedSample>& gnss,
                        double offset_s) {
  if (livo.empty()) return kInf;
  return std::sqrt(misfit(livo, gnss, offset_s).mse);
}

}  // namespace livgo::fusion
