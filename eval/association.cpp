#include "eval/association.hpp"

#include <algorithm>
#include <cmath>

namespace livgo::eval {

namespace {

Eigen::Isometry3d interpolate(const StampedPose& a, const StampedPose& b, Time t) {
  const double f =
      static_cast<double>(diff_ns(t, a.time)) / static_cast<double>(diff_ns(b.time, a.time));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = a.orientation.slerp(f, b.orientation).toRotationMatrix();
  T.translation() = a.position + f * (b.position - a.position);
  return T;
}

}  // namespace

std::optional<GroundTruthSample> ground_truth_at(const std::vector<StampedPose>& gt, Time t,
                                                 const AssociationOptions& options) {
  const int64_t max_dt_ns = std::llround(options.max_dt_s * 1e9);
  // First ground-truth pose at or after t.
  const auto after = std::lower_bound(gt.begin(), gt.end(), t,
                                      [](const StampedPose& p, Time x) { return p.time < x; });
  if (after != gt.end() && after->time == t) return GroundTruthSample{after->pose(), false};
  const bool has_after = after != gt.end() && diff_ns(after->time, t) <= max_dt_ns;
  const bool has_before = after != gt.begin() && diff_ns(t, std::prev(after)->time) <= max_dt_ns;
  if (has_before && has_after)
    return GroundTruthSample{interpolate(*std::prev(after), *after, t), true};
  if (has_before) return GroundTruthSample{std::prev(after)->pose(), false};
  if (has_after) return GroundTruthSample{after->pose(), false};
  return std::nullopt;
}

MatchedPoses associate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                       const AssociationOptions& options) {
  MatchedPoses matched;
  for (size_t i = 0; i < est.size(); ++i) {
    const auto sample = ground_truth_at(gt, est[i].time, options);
    if (!sample) continue;
    matched.times.push_back(est[i].time);
    matched.gt.push_back(sample->pose);
    matched.est.push_back(est[i].pose());
    matched.est_index.push_back(i);
    if (sample->interpolated) ++matched.interpolated;
  }
  return matched;
}

}  // namespace livgo::eval
