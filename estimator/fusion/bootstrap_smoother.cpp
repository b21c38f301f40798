#include "estimator/fusion/bootstrap_smoother.hpp"

#include <algorithm>
#include <cmath>

namespace livgo::fusion {

std::vector<Eigen::Vector3d> smooth_span_corrections(const std::vector<SpanNode>& nodes,
                                                     const std::vector<SpanFix>& fixes,
                                                     const Eigen::Vector3d& end_correction,
                                                     double end_variance, double max_gap_s) {
  const size_t n = nodes.size();
  std::vector<Eigen::Vector3d> out(n, end_correction);
  if (n == 0) return out;
  // Fixes by node.
  std::vector<std::vector<const SpanFix*>> at(n);
  for (const SpanFix& f : fixes) {
    const auto it = std::lower_bound(nodes.begin(), nodes.end(), f.t_s,
                                     [](const SpanNode& a, double t) { return a.t_s < t; });
    size_t k = static_cast<size_t>(it - nodes.begin());
    if (k == n || (k > 0 && f.t_s - nodes[k - 1].t_s < nodes[k].t_s - f.t_s)) --k;
    if (std::abs(nodes[k].t_s - f.t_s) <= max_gap_s) at[k].push_back(&f);
  }
  // Unknown at the start: the fixes and the end decide.
  constexpr double kFree = 1e6;
  std::vector<double> xf(n), pf(n), xp(n), pp(n);
  for (int axis = 0; axis < 3; ++axis) {
    double x = 0.0, p = kFree;
    auto update = [&](double z, double r) {
      const double k = p / (p + r);
      x += k * (z - x);
      p *= 1.0 - k;
    };
    for (size_t k = 0; k < n; ++k) {
      if (k > 0) p += std::max(0.0, nodes[k].drift_variance[axis]);
      xp[k] = x;
      pp[k] = p;
      for (const SpanFix* f : at[k]) update(f->misfit[axis], std::max(1e-6, f->variance[axis]));
      if (k + 1 == n) update(end_correction[axis], std::max(1e-12, end_variance));
      xf[k] = x;
      pf[k] = p;
    }
    // Backward pass; a node with no growth after it shares its successor's correction.
    double xs = xf[n - 1];
    out[n - 1][axis] = xs;
    for (size_t k = n - 1; k-- > 0;) {
      const double gain = pp[k + 1] > 0.0 ? pf[k] / pp[k + 1] : 1.0;
      xs = xf[k] + gain * (xs - xp[k + 1]);
      out[k][axis] = xs;
    }
  }
  return out;
}

}  // namespace livgo::fusion
