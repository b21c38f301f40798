// One GNSS-only filter epoch (masks, SPP + RAIM, Doppler, TDCP and pseudorange updates) on the
// real Septentrio rover log, epoch after epoch. Issue 5 asks for under 0.5 ms with about 30
// satellites. Skips when ../shared/data is absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/gnss_filter.hpp"

namespace {

const std::string kDir = std::string(LIVGO_SHARED_DATA_DIR) + "/gnss/septentrio_static/";

void BM_GnssFilterEpochSeptentrio(benchmark::State& state) {
  if (!std::filesystem::exists(kDir + "rover.obs")) {
    state.SkipWithError("no ../shared/data/gnss/septentrio_static");
    return;
  }
  const livgo::rtk::Navigation nav = livgo::rtk::read_rinex_nav({kDir + "base.nav"});
  const livgo::rtk::ObservationFile obs = livgo::rtk::read_rinex_obs(kDir + "rover.obs", &nav);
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
BENCHMARK(BM_GnssFilterEpochSeptentrio)->Unit(benchmark::kMicrosecond);

}  // namespace
