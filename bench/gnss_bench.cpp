// One GNSS-only filter epoch (masks, SPP + RAIM, Doppler, TDCP and pseudorange updates) on the
// real Septentrio rover log, epoch after epoch: all of it (about 40 satellites, 176 signals on up
// to three frequencies) and cut to the first 30 satellites of each epoch with all their
// signals (issue 5 asks for under 0.5 ms with 30 satellites). Skips when ../shared/data is
// absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/gnss_filter.hpp"
#include "estimator/gnss/ionosphere_leveller.hpp"

namespace {

const std::string kDir = std::string(LIVGO_SHARED_DATA_DIR) + "/gnss/septentrio_static/";

// Each epoch's observations of its first `max_satellites` satellites (0: all).
void keep_satellites(livgo::rtk::ObservationFile& obs, size_t max_satellites) {
  if (max_satellites == 0) return;
  for (livgo::GnssEpoch& epoch : obs.epochs) {
    std::set<livgo::SatelliteId> kept;
    std::vector<livgo::GnssObservation> out;
    for (const auto& o : epoch.observations) {
      if (kept.count(o.sat) == 0 && kept.size() == max_satellites) continue;
      kept.insert(o.sat);
      out.push_back(o);
    }
    epoch.observations = std::move(out);
  }
}

void BM_GnssFilterEpochSeptentrio(benchmark::State& state) {
  if (!std::filesystem::exists(kDir + "rover.obs")) {
    state.SkipWithError("no ../shared/data/gnss/septentrio_static");
    return;
  }
  const livgo::rtk::Navigation nav = livgo::rtk::read_rinex_nav({kDir + "base.nav"});
  livgo::rtk::ObservationFile obs = livgo::rtk::read_rinex_obs(kDir + "rover.obs", &nav);
  keep_satellites(obs, static_cast<size_t>(state.range(0)));
  livgo::gnss::GnssFilter filter(nav, livgo::gnss::SppOptions{}, livgo::gnss::GnssFilterOptions{});
  size_t next = 0;
  double satellites = 0.0;
  for (auto _ : state) {
    if (next == obs.epochs.size()) {
      state.PauseTiming();
      filter.reset();
      next = 0;
      state.ResumeTiming();
    }
    const livgo::GnssEpoch& epoch = obs.epochs[next++];
    satellites += static_cast<double>(epoch.observations.size());
    benchmark::DoNotOptimize(filter.process(epoch));
  }
  state.counters["observations_per_epoch"] =
      benchmark::Counter(satellites, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GnssFilterEpochSeptentrio)
    ->ArgName("max_satellites")
    ->Arg(0)
    ->Arg(30)
    ->Unit(benchmark::kMicrosecond);

// The carrier-levelled ionosphere's share of an epoch (the fusion runs it on every epoch on
// arrival): one annotate() of the whole epoch, the epoch copied outside the timing.
void BM_IonosphereLevellerEpochSeptentrio(benchmark::State& state) {
  if (!std::filesystem::exists(kDir + "rover.obs")) {
    state.SkipWithError("no ../shared/data/gnss/septentrio_static");
    return;
  }
  const livgo::rtk::Navigation nav = livgo::rtk::read_rinex_nav({kDir + "base.nav"});
  const livgo::rtk::ObservationFile obs = livgo::rtk::read_rinex_obs(kDir + "rover.obs", &nav);
  auto leveller = std::make_unique<livgo::gnss::IonosphereLeveller>(livgo::gnss::enabled_leveller_options());
  size_t next = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (next == obs.epochs.size()) {
      leveller = std::make_unique<livgo::gnss::IonosphereLeveller>(livgo::gnss::enabled_leveller_options());
      next = 0;
    }
    livgo::GnssEpoch epoch = obs.epochs[next++];
    state.ResumeTiming();
    leveller->annotate(epoch, nav);
    benchmark::DoNotOptimize(epoch.observations.data());
  }
}
BENCHMARK(BM_IonosphereLevellerEpochSeptentrio)->Unit(benchmark::kMicrosecond);

}  // namespace
