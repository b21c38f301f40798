// Micro-benchmarks of the core helpers that sit on per-point / per-sample hot paths.
#include <benchmark/benchmark.h>

#include <random>

#include "core/lie.hpp"
#include "core/time.hpp"

namespace {

void BM_So3ExpLog(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.5);
  const Eigen::Vector3d phi(n(rng), n(rng), n(rng));
  for (auto _ : state) {
    const Eigen::Matrix3d R = livgo::so3::exp(phi);
    benchmark::DoNotOptimize(livgo::so3::log(R));
  }
}
BENCHMARK(BM_So3ExpLog);

void BM_RightJacobian(benchmark::State& state) {
  const Eigen::Vector3d phi(0.1, -0.2, 0.3);
  for (auto _ : state) benchmark::DoNotOptimize(livgo::so3::right_jacobian(phi));
}
BENCHMARK(BM_RightJacobian);

void BM_TimeUtcRoundTrip(benchmark::State& state) {
  livgo::Time t = livgo::Time::from_week_tow(2300, 12345.678);
  for (auto _ : state) {
    benchmark::DoNotOptimize(livgo::Time::from_utc_ns(t.to_utc_ns()));
    t = t.add_ns(1000);
  }
}
BENCHMARK(BM_TimeUtcRoundTrip);

}  // namespace
