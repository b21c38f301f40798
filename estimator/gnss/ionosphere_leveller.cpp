#include "estimator/gnss/ionosphere_leveller.hpp"

#include <algorithm>
#include <cmath>

#include "core/rtklib/atmosphere.hpp"
#include "estimator/gnss/measurement_models.hpp"

namespace livgo::gnss {

void IonosphereLevellerOptions::bind(ConfigSection& s) {
  s.field("enable", enable,
          "correct single-frequency codes by the ionosphere a second frequency's carrier levels");
  s.field("second_signals", second_signals,
          "the pair's second signal, in order of preference (its first is SPP's code)");
  s.field("max_gap_s", max_gap_s, "a longer gap starts a new arc, s");
  s.field("slip_m", slip_m, "a geometry-free phase step beyond this starts a new arc, m");
  s.field("correlation_s", correlation_s, "code errors' correlation time, s");
  s.field("min_epochs", min_epochs, "epochs of an arc before it gives an estimate");
  s.field("batch", batch, "livgo map: level every epoch of an arc by the whole arc (a first pass)");
  s.field("min_spread_m", min_spread_m, "floor of the code-minus-phase spread, m");
}

namespace {

// Code and phase of one signal, group delay removed, in metres.
struct Signal {
  const GnssObservation* observation = nullptr;
  double frequency_hz = 0.0;
  double code_m = 0.0;
  double phase_m = 0.0;
};

std::optional<Signal> with_phase(const GnssObservation* o, const rtk::Navigation& navigation) {
  if (!o || !std::isfinite(o->carrier_phase_cycles) || o->carrier_phase_cycles == 0.0) {
    return std::nullopt;
  }
  const std::optional<CodeMeasurement> code = code_measurement(*o, navigation);
  if (!code) return std::nullopt;
  Signal s;
  s.observation = o;
  s.frequency_hz = code->frequency_hz;
  s.code_m = code->pseudorange_m - code->code_bias_m;
  s.phase_m = o->carrier_phase_cycles * kSpeedOfLight / code->frequency_hz;
  return s;
}

}  // namespace

IonosphereLeveller::IonosphereLeveller(IonosphereLevellerOptions options, const SppOptions& spp)
    : options_(std::move(options)),
      spp_(spp),
      first_signals_(parse_signals(spp.signals, "spp.signals")),
      second_signals_(
          parse_signals(options_.second_signals, "levelled_ionosphere.second_signals")) {}

int IonosphereLeveller::arcs_started() const {
  int n = 0;
  for (const auto& [sat, count] : arcs_per_satellite_) n += count;
  return n;
}

void IonosphereLeveller::observe(const GnssEpoch& epoch, const rtk::Navigation& navigation) {
  add(epoch, navigation);
}

void IonosphereLeveller::annotate(GnssEpoch& epoch, const rtk::Navigation& navigation) {
  const std::map<SatelliteId, Estimate> estimates = add(epoch, navigation);
  if (estimates.empty()) return;
  for (GnssObservation& o : epoch.observations) {
    const auto it = estimates.find(o.sat);
    if (it == estimates.end()) continue;
    o.ionosphere_l1_m = it->second.delay_l1_m;
    o.ionosphere_l1_std_m = it->second.sigma_l1_m;
  }
}

std::map<SatelliteId, IonosphereLeveller::Estimate> IonosphereLeveller::add(
    const GnssEpoch& epoch, const rtk::Navigation& navigation) {
  std::map<SatelliteId, Estimate> estimates;
  if (!options_.enable) return estimates;
  if (last_epoch_ && !(*last_epoch_ < epoch.t)) return estimates;
  last_epoch_ = epoch.t;
  std::map<SatelliteId, std::vector<const GnssObservation*>> by_satellite;
  for (const GnssObservation& o : epoch.observations) by_satellite[o.sat].push_back(&o);
  for (const auto& [sat, observations] : by_satellite) {
    // SPP's code and a second signal, both with phase, on two frequencies.
    const GnssObservation* first = pick_signal(observations, first_signals_, spp_);
    const std::optional<Signal> a = with_phase(first, navigation);
    std::optional<Signal> b =
        a ? with_phase(pick_signal(observations, second_signals_, spp_, first), navigation)
          : std::nullopt;
    if (b && std::abs(b->frequency_hz - a->frequency_hz) < 1e6) b.reset();
    if (!a || !b) {
      const auto it = arcs_.find(sat);
      if (it != arcs_.end()) {
        record_finished(sat, it->second);
        arcs_.erase(it);
      }
      continue;
    }
    const double gf_phase = a->phase_m - b->phase_m;
    const double gf_code = b->code_m - a->code_m;
    const double d = gf_code - gf_phase;
    Arc& arc = arcs_[sat];
    const bool lost_lock = (a->observation->lli & 1) || (b->observation->lli & 1);
    const bool restart = arc.level.n == 0 || arc.first != a->observation->code ||
                         arc.second != b->observation->code || lost_lock ||
                         diff_seconds(epoch.t, arc.last) > options_.max_gap_s ||
                         std::abs(gf_phase - arc.last_gf_phase_m) > options_.slip_m;
    if (restart) {
      if (arc.level.n > 0) record_finished(sat, arc);
      arc = Arc{};
      arc.first = a->observation->code;
      arc.second = b->observation->code;
      arc.start = epoch.t;
      arc.index = arcs_per_satellite_[sat]++;
    }
    arc.last = epoch.t;
    arc.last_gf_phase_m = gf_phase;
    ArcLevel& running = arc.level;
    ++running.n;
    const double delta = d - running.mean;
    running.mean += delta / running.n;
    running.m2 += delta * (d - running.mean);
    running.span_s = diff_seconds(epoch.t, arc.start);
    const int min_epochs = std::max(2, options_.min_epochs);
    // The level: the running one, or in the second batch pass the whole arc's.
    ArcLevel level = running;
    if (final_) {
      const auto it = final_->find(sat);
      if (it == final_->end() || arc.index < 0 ||
          arc.index >= static_cast<int>(it->second.size())) {
        continue;
      }
      level = it->second[static_cast<size_t>(arc.index)];
    }
    if (level.n < min_epochs) continue;
    if (running.n == (final_ ? 1 : min_epochs)) ++arcs_levelled_;
    const double gamma_minus_1 =
        (a->frequency_hz * a->frequency_hz) / (b->frequency_hz * b->frequency_hz) - 1.0;
    const double spread = std::max(options_.min_spread_m, std::sqrt(level.m2 / (level.n - 1)));
    const double independent =
        std::min<double>(level.n, 1.0 + level.span_s / std::max(1e-3, options_.correlation_s));
    const double on_first = (gf_phase + level.mean) / gamma_minus_1;
    const double sigma_on_first = spread / std::sqrt(independent) / std::abs(gamma_minus_1);
    const double to_l1 = 1.0 / rtk::iono_scale_from_l1(a->frequency_hz);
    estimates[sat] = {on_first * to_l1, sigma_on_first * to_l1};
  }
  return estimates;
}

void IonosphereLeveller::store(FinalLevels& levels, SatelliteId sat, const Arc& arc) {
  if (arc.index < 0) return;
  auto& list = levels[sat];
  const auto i = static_cast<size_t>(arc.index);
  if (list.size() <= i) list.resize(i + 1);
  list[i] = arc.level;
}

void IonosphereLeveller::record_finished(SatelliteId sat, const Arc& arc) {
  if (!final_) store(finished_, sat, arc);
}

IonosphereLeveller::FinalLevels IonosphereLeveller::final_levels() const {
  FinalLevels out = finished_;
  for (const auto& [sat, arc] : arcs_) store(out, sat, arc);
  return out;
}

void IonosphereLeveller::use_final_levels(FinalLevels levels) { final_ = std::move(levels); }

}  // namespace livgo::gnss
