#pragma once
// Time series of samples that carry their time in `t_s` (speeds, velocities, the lever arm
// fit's LIVO samples): the checks and the high-pass the time calibration and the lever arm fit
// share.
#include <tuple>
#include <vector>

namespace livgo::fusion {

// Strictly increasing times; `!(a > b)` also rejects NaN times.
template <typename Sample>
bool increasing(const std::vector<Sample>& s) {
  for (size_t k = 1; k < s.size(); ++k)
    if (!(s[k].t_s > s[k - 1].t_s)) return false;
  return true;
}

// A high-pass: each sample minus the mean, over [t - w, t + w], of the members named, for the
// samples with a full window on both sides (the ends are dropped). Drops what the IMU's
// integrated velocity drifts by. Samples in increasing time.

template <class Sample, class... Fields>
std::vector<Sample> subtract_moving_mean(const std::vector<Sample>& s, double half_window_s,
                                         Fields Sample::*... fields) {
  std::vector<Sample> out;
  if (s.empty() || !(half_window_s > 0.0)) return out;
  // Running sums over the window [begin, end), two indices moving forward; `eps` keeps the
  // window symmetric on regularly spaced stamps despite rounding.
  const double w = half_window_s, eps = 1e-9;
  std::tuple<Fields...> sums{Fields(s.front().*fields - s.front().*fields)...};  // zeros
  size_t begin = 0, end = 0;
  for (const Sample& c : s) {
    if (c.t_s - w < s.front().t_s - eps || c.t_s + w > s.back().t_s + eps) continue;
    for (; end < s.size() && s[end].t_s <= c.t_s + w + eps; ++end) {
      std::apply([&](auto&... sum) { ((sum += s[end].*fields), ...); }, sums);
    }
    for (; s[begin].t_s < c.t_s - w - eps; ++begin) {
      std::apply([&](auto&... sum) { ((sum -= s[begin].*fields), ...); }, sums);
    }
    const double n = static_cast<double>(end - begin);
    Sample high = c;
    std::apply([&](const auto&... sum) { ((high.*fields = c.*fields - sum / n), ...); }, sums);
    out.push_back(high);
  }
  return out;
}

}  // namespace livgo::fusion
