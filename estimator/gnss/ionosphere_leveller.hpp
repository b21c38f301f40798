#pragma once
// The ionosphere from a second frequency without the iono-free combination's noise: the
// geometry-free carrier phase (lambda1 phi1 - lambda2 phi2) follows the slant ionosphere's
// changes to millimetres but carries an unknown constant per arc (the ambiguities); the
// geometry-free code (P2 - P1, group delays removed) has no constant but decimetres to metres
// of noise and multipath. Their difference, averaged over a continuous arc, levels the phase
// to the code:
//
//   (gamma - 1) I1 = GF_phase + mean_arc(GF_code - GF_phase),  gamma = (f1 / f2)^2
//
// (Non-dispersive errors, NLOS extra path included, cancel in both.) The estimate's sigma is
// the spread of (GF_code - GF_phase) over sqrt of the arc's independent samples (code errors
// are correlated over `correlation_s`). The pseudorange models then combine it with Klobuchar
// by their variances (measurement_models.hpp ionosphere_correction): early in an arc it is the
// broadcast model's, after tens of seconds the levelled one's. A receiver's inter-frequency
// bias is the same for every satellite of a system and goes into its clock.
//
// The iono-free combination (spp.iono_free) removes the ionosphere exactly with about three
// times one signal's code noise; on the simulator's logs, whose broadcast ionosphere is off by
// 30 %, that was worse than Klobuchar except on the UAV flight (README, "GNSS only").
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/spp.hpp"

namespace livgo::gnss {

// YAML section `levelled_ionosphere`.
struct IonosphereLevellerOptions {
  bool enable = false;
  // The pair: the code SPP uses (spp.signals), so the level is of the very code the models
  // correct, and the first of these with phase on another frequency. Civil signals first,
  // unlike spp.second_signals (the iono-free pair's, semi-codeless P(Y) first): with 2W the
  // Septentrio rover's L1 SPP came out 0.70 / 0.93 m horizontal / vertical, with 2L 0.71 / 0.55.
  std::vector<std::string> second_signals{"G2L", "G2X", "G5Q", "G5X", "G2W", "R2C", "R2P", "E5Q",
                                          "E5X", "E7Q", "E7X", "C7I", "C6I", "J2L", "J5Q"};
  double max_gap_s = 1.5;  // a longer gap starts a new arc
  double slip_m = 0.04;    // a geometry-free phase step beyond this starts a new arc
  double correlation_s = 5.0;
  int min_epochs = 10;  // an arc gives an estimate from this many epochs on
  // Where the whole log is at hand (livgo map, gnss solve): every epoch of an arc gets the
  // whole arc's level and sigma (a first pass; pipeline/batch_ionosphere.hpp). Off: measured
  // mixed (README "GNSS fusion"), though the whole-arc level is the better estimate.
  bool batch = false;
  // Floor of the code-minus-phase spread used for the sigma: within the first seconds of an
  // arc the spread of correlated multipath reads low (campus seed 2 with 0.2: ATE 0.33 m,
  // with 1.0: 0.055).
  double min_spread_m = 1.0;
  void bind(ConfigSection& s);
};

// The fusion's default (`gnss.levelled_ionosphere`); `gnss_solve` keeps it off by default.
inline IonosphereLevellerOptions enabled_leveller_options() {
  IonosphereLevellerOptions o;
  o.enable = true;
  return o;
}

class IonosphereLeveller {
 public:
  // `spp`: the code signals (spp.signals) and the plausible pseudorange window.
  explicit IonosphereLeveller(IonosphereLevellerOptions options = {}, const SppOptions& spp = {});

  // Adds this epoch to each satellite's arc and writes the estimate (ionosphere_l1_m and
  // _std_m, GPS L1 reference) into every observation of the satellites whose arc has one.
  // Epochs not after the previous one change nothing. Needs the frequencies (GLONASS channels)
  // and group delays of `navigation`.
  void annotate(GnssEpoch& epoch, const rtk::Navigation& navigation);
  // The same without writing: a batch's first pass.
  void observe(const GnssEpoch& epoch, const rtk::Navigation& navigation);

  int arcs_started() const;
  int arcs_levelled() const { return arcs_levelled_; }  // that reached min_epochs

  // Batch use, where the whole log is at hand (livgo map): a first leveller sees every epoch,
  // `final_levels()` then holds each arc's level over the whole arc; a second leveller given
  // them (`use_final_levels`) and the same epochs in the same order cuts the same arcs and
  // annotates every epoch of an arc with the whole arc's level and sigma, from its first
  // epoch on, instead of the running mean.
  struct ArcLevel {
    int n = 0;
    double mean = 0.0, m2 = 0.0;
    double span_s = 0.0;
  };
  using FinalLevels = std::map<SatelliteId, std::vector<ArcLevel>>;
  FinalLevels final_levels() const;
  void use_final_levels(FinalLevels levels);

 private:
  struct Arc {
    std::array<char, 2> first{}, second{};
    Time last;
    Time start;
    double last_gf_phase_m = 0.0;
    ArcLevel level;  // of GF_code - GF_phase so far (Welford), span to `last`
    int index = -1;  // of this satellite's arcs, from 0
  };
  struct Estimate {
    double delay_l1_m, sigma_l1_m;
  };
  // observe() and annotate(): the arcs moved on by the epoch, and their estimates.
  std::map<SatelliteId, Estimate> add(const GnssEpoch& epoch, const rtk::Navigation& navigation);
  static void store(FinalLevels& levels, SatelliteId sat, const Arc& arc);
  void record_finished(SatelliteId sat, const Arc& arc);

  IonosphereLevellerOptions options_;
  SppOptions spp_;
  std::vector<SignalId> first_signals_, second_signals_;
  std::map<SatelliteId, Arc> arcs_;
  std::map<SatelliteId, int> arcs_per_satellite_;
  FinalLevels finished_;  // arcs cut off, with their levels (first pass)
  std::optional<FinalLevels> final_;
  std::optional<Time> last_epoch_;
  int arcs_levelled_ = 0;
};

}  // namespace livgo::gnss
