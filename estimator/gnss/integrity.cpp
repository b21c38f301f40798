#include "estimator/gnss/integrity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/statistics.hpp"
#include "core/error.hpp"

namespace livgo::gnss {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Regularised lower incomplete gamma P(a, x) (Numerical Recipes gser / gcf).
double lower_regularized_gamma(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-17) break;
    }
    return sum * std::exp(log_prefix);
  }
  // Continued fraction for Q = 1 - P (modified Lentz).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-17) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

double chi_square_pdf(double x, int dof) {
  if (x <= 0.0) return 0.0;
  const double k = 0.5 * dof;
  return std::exp((k - 1.0) * std::log(x) - 0.5 * x - k * std::log(2.0) - std::lgamma(k));
}


}  // namespace

// ---- masks ----

void MaskOptions::bind(ConfigSection& s) {
  s.field("min_cn0_dbhz", min_cn0_dbhz, "observations below this C/N0 are dropped, dB-Hz");
  s.field("min_elevation_deg", min_elevation_deg, "satellites below this elevation are dropped");
  s.field("reject_unknown_cn0", reject_unknown_cn0, "drop observations without a C/N0");
}

MaskResult apply_mask(const MaskOptions& options, double cn0_dbhz, double elevation_rad) {
  if (std::isnan(cn0_dbhz) ? options.reject_unknown_cn0 : cn0_dbhz < options.min_cn0_dbhz) {
    return MaskResult::low_cn0;
  }
  if (elevation_rad < options.min_elevation_deg * kDegToRad) return MaskResult::low_elevation;
  return MaskResult::pass;
}

void MaskCounts::add(MaskResult result) {
  switch (result) {
    case MaskResult::pass:
      ++passed;
      break;
    case MaskResult::low_cn0:
      ++low_cn0;
      break;
    case MaskResult::low_elevation:
      ++low_elevation;
      break;
  }
}

// ---- chi-square ----

double chi_square_cdf(double x, int dof) {
  if (dof < 1) throw Error("chi_square_cdf: dof must be >= 1, got " + std::to_string(dof));
  return lower_regularized_gamma(0.5 * dof, 0.5 * x);
}

double chi_square_quantile(double probability, int dof) {
  if (dof < 1) throw Error("chi_square_quantile: dof must be >= 1, got " + std::to_string(dof));
  if (!(probability > 0.0 && probability < 1.0)) {
    throw Error("chi_square_quantile: probability must be in (0, 1), got " +
                std::to_string(probability));
  }
  double lo = 0.0, hi = std::max(1.0, static_cast<double>(dof));
  while (chi_square_cdf(hi, dof) < probability) lo = hi, hi *= 2.0;
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < 200; ++i) {
    const double f = chi_square_cdf(x, dof) - probability;
    (f < 0.0 ? lo : hi) = x;
    const double slope = chi_square_pdf(x, dof);
    double next = slope > 0.0 ? x - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-12 * std::max(1.0, x)) return next;
    x = next;
  }
  return x;
}

double ChiSquareThresholds::operator()(int dof) {
  if (dof < 1) return std::numeric_limits<double>::infinity();
  if (static_cast<size_t>(dof) >= cache_.size()) cache_.resize(static_cast<size_t>(dof) + 1, 0.0);
  double& value = cache_[static_cast<size_t>(dof)];
  if (value == 0.0) value = chi_square_quantile(probability_, dof);
  return value;
}

void ChiSquareOptions::bind(ConfigSection& s) {
  s.field("probability", probability, "chi-square gate probability (false alarm = 1 - p)");
}

GateResult chi_square_gate(const Eigen::VectorXd& residual,
                           const Eigen::MatrixXd& innovation_covariance, double probability) {
  GateResult out;
  out.dof = static_cast<int>(residual.size());
  if (out.dof == 0) {
    out.passed = true;
    return out;
  }
  out.threshold = chi_square_quantile(probability, out.dof);
  const Eigen::LLT<Eigen::MatrixXd> llt(innovation_covariance);
  if (llt.info() != Eigen::Success) {
    out.statistic = std::numeric_limits<double>::infinity();
    return out;
  }
  const Eigen::VectorXd whitened = llt.matrixL().solve(residual);
  out.statistic = whitened.squaredNorm();
  out.passed = out.statistic < out.threshold;
  return out;
}

GateResult chi_square_gate(const Eigen::VectorXd& residual, const Eigen::MatrixXd& H,
                           const Eigen::MatrixXd& P, const Eigen::MatrixXd& V, double probability) {
  const Eigen::MatrixXd S = H * P * H.transpose() + V;
  return chi_square_gate(residual, S, probability);
}

// ---- cycle slips ----

void CycleSlipOptions::bind(ConfigSection& s) {
  s.field("use_lli", use_lli, "a set loss-of-lock bit is a slip");
  s.field("use_doppler", use_doppler, "compare the phase change with the Doppler integral");
  s.field("doppler_threshold_cycles", doppler_threshold_cycles,
          "phase minus Doppler-predicted change above this is a slip, cycles");
  s.field("doppler_max_interval_s", doppler_max_interval_s,
          "longest interval over which the Doppler test is run, s");
  s.field("use_geometry_free", use_geometry_free, "geometry-free phase jump test (two bands)");
  s.field("geometry_free_threshold_m", geometry_free_threshold_m,
          "geometry-free jump above this is a slip, m");
  s.field("max_gap_s", max_gap_s, "a track unseen for longer restarts, s");
  s.field("clock_jump_threshold_m", clock_jump_threshold_m,
          "common phase jump above this is a receiver clock jump, m");
}

TrackReport::TrackReport() : doppler_discrepancy_cycles(kNaN), geometry_free_jump_m(kNaN) {}

const TrackReport* SlipReport::find(SatelliteId sat, std::array<char, 2> code) const {
  for (const TrackReport& track : tracks) {
    if (track.sat == sat && track.code == code) return &track;
  }
  return nullptr;
}

bool SlipReport::is_continuous(SatelliteId sat, std::array<char, 2> code) const {
  const TrackReport* track = find(sat, code);
  return track && track->status == TrackStatus::continuous;
}

SlipReport CycleSlipDetector::update(const GnssEpoch& epoch) {
  SlipReport report;
  report.t = epoch.t;
  std::vector<const GnssObservation*> phased;
  for (const GnssObservation& o : epoch.observations) {
    if (std::isfinite(o.carrier_phase_cycles) && o.frequency_hz > 0.0) phased.push_back(&o);
  }
  const size_t n = phased.size();

  // The satellite's primary track for the geometry-free combination: band 1 if tracked.
  std::map<SatelliteId, size_t> primary;
  for (size_t i = 0; i < n; ++i) {
    const auto it = primary.find(phased[i]->sat);
    if (it == primary.end()) {
      primary.emplace(phased[i]->sat, i);
    } else if (phased[it->second]->code[0] != '1' && phased[i]->code[0] == '1') {
      it->second = i;
    }
  }

  report.tracks.resize(n);
  std::vector<const Track*> previous(n, nullptr);
  std::vector<double> discrepancy_m(n, kNaN), range_rate(n, kNaN);
  for (size_t i = 0; i < n; ++i) {
    const GnssObservation& o = *phased[i];
    TrackReport& track = report.tracks[i];
    track.sat = o.sat;
    track.code = o.code;
    const auto it = tracks_.find(Key{o.sat, o.code});
    if (it == tracks_.end()) continue;
    const double dt = diff_seconds(epoch.t, it->second.t);
    if (dt <= 0.0 || dt > options_.max_gap_s) continue;
    previous[i] = &it->second;
    track.status = TrackStatus::continuous;
    track.interval_s = dt;
    if (options_.use_lli && (o.lli & kLliSlip)) track.causes |= kSlipLli;
    const Track& before = it->second;
    if (options_.use_doppler && dt <= options_.doppler_max_interval_s &&
        std::isfinite(o.doppler_hz) && std::isfinite(before.doppler_hz)) {
      const double lambda = o.wavelength_m();
      const double mean_doppler = 0.5 * (o.doppler_hz + before.doppler_hz);
      discrepancy_m[i] =
          lambda * ((o.carrier_phase_cycles - before.phase_cycles) + mean_doppler * dt);
      range_rate[i] = -lambda * mean_doppler;
    }
  }

  // The receiver clock moves every track by (c - rate_i) dt: phase integrates the clock, the
  // Doppler samples its drift, so clock noise between epochs (centimetres) and clock jumps
  // (1 ms steps) are common to all tracks. Estimate that step robustly and remove it, so that
  // only the tracks that really slipped stay out of line.
  std::vector<double> steps;
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(discrepancy_m[i])) {
      steps.push_back(discrepancy_m[i] / (kSpeedOfLight - range_rate[i]));
    }
  }
  constexpr size_t kMinTracksForClockStep = 3;
  if (steps.size() >= kMinTracksForClockStep) {
    const double step_s = median(steps);
    report.clock_step_s = step_s;
    report.clock_jump = std::abs(step_s) * kSpeedOfLight > options_.clock_jump_threshold_m;
    for (size_t i = 0; i < n; ++i) {
      discrepancy_m[i] -= (kSpeedOfLight - range_rate[i]) * step_s;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(discrepancy_m[i])) continue;
    TrackReport& track = report.tracks[i];
    track.doppler_discrepancy_cycles = discrepancy_m[i] / phased[i]->wavelength_m();
    if (std::abs(track.doppler_discrepancy_cycles) > options_.doppler_threshold_cycles) {
      track.causes |= kSlipDoppler;
    }
  }

  // Geometry-free: each other band against the primary; a jump flags that band, and the
  // primary when every pair it is in jumped (then it is the likelier culprit) unless its own
  // Doppler test passed.
  std::vector<double> geometry_free(n, kNaN);
  std::map<SatelliteId, std::pair<int, int>> primary_pairs;  // pairs tested, pairs jumped
  for (size_t i = 0; i < n; ++i) {
    const size_t p = primary.at(phased[i]->sat);
    const GnssObservation& a = *phased[p];
    const GnssObservation& b = *phased[i];
    if (p == i || std::abs(a.frequency_hz - b.frequency_hz) < 1e6) continue;
    geometry_free[i] =
        a.wavelength_m() * a.carrier_phase_cycles - b.wavelength_m() * b.carrier_phase_cycles;
    if (!options_.use_geometry_free || !previous[i] || !previous[p]) continue;
    const Track& before = *previous[i];
    if (before.primary_code != a.code || !std::isfinite(before.geometry_free_m)) continue;
    TrackReport& track = report.tracks[i];
    track.geometry_free_jump_m = geometry_free[i] - before.geometry_free_m;
    const bool jumped = std::abs(track.geometry_free_jump_m) > options_.geometry_free_threshold_m;
    if (jumped) track.causes |= kSlipGeometryFree;
    std::pair<int, int>& count = primary_pairs[a.sat];
    ++count.first;
    if (jumped) ++count.second;
  }
  for (const auto& [sat, count] : primary_pairs) {
    TrackReport& track = report.tracks[primary.at(sat)];
    // A primary the Doppler test cleared did not cause the jump: the other band did.
    const bool doppler_cleared =
        std::isfinite(track.doppler_discrepancy_cycles) && !(track.causes & kSlipDoppler);
    if (count.first > 0 && count.second == count.first && !doppler_cleared) {
      track.causes |= kSlipGeometryFree;
    }
  }

  for (TrackReport& track : report.tracks) {
    if (track.status == TrackStatus::continuous && track.causes)
      track.status = TrackStatus::slipped;
    switch (track.status) {
      case TrackStatus::continuous:
        ++report.continuous;
        break;
      case TrackStatus::slipped:
        ++report.slipped;
        break;
      case TrackStatus::new_track:
        ++report.new_tracks;
        break;
    }
  }

  for (size_t i = 0; i < n; ++i) {
    const GnssObservation& o = *phased[i];
    Track& track = tracks_[Key{o.sat, o.code}];
    track.t = epoch.t;
    track.phase_cycles = o.carrier_phase_cycles;
    track.doppler_hz = o.doppler_hz;
    track.frequency_hz = o.frequency_hz;
    track.geometry_free_m = geometry_free[i];
    track.primary_code = phased[primary.at(o.sat)]->code;
  }
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    it = diff_seconds(epoch.t, it->second.t) > options_.max_gap_s ? tracks_.erase(it)
                                                                  : std::next(it);
  }
  return report;
}

}  // namespace livgo::gnss
