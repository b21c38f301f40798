#include "pipeline/bootstrap_span.hpp"

#include <algorithm>
#include <cmath>

#include "estimator/fusion/bootstrap_smoother.hpp"

namespace livgo::pipeline {

SpanCorrection bootstrap_span_correction(const fusion::Georeference& g,
                                         const eval::Trajectory& trajectory,
                                         const std::vector<PoseConfidence>& confidence,
                                         const Eigen::Vector3d& join_shift_G,
                                         const fusion::SpanSmootherOptions& options) {
  const auto& a = g.alignment;
  std::vector<fusion::SpanNode> nodes;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < trajectory.poses.size(); ++k) {
    if (g.conditioned_at < trajectory.poses[k].time) break;
    const Eigen::Vector3d variance =
        (a.E_R_G * confidence[k].position_covariance_G * a.E_R_G.transpose()).diagonal();
    fusion::SpanNode n;
    n.t_s = trajectory.poses[k].time.seconds();
    n.lidar_information = confidence[k].lidar_information;
    if (k > 0) {
      n.drift_variance = variance - previous;
      n.displacement = a.E_R_G * (trajectory.poses[k].position - trajectory.poses[k - 1].position);
    }
    previous = variance;
    nodes.push_back(n);
  }
  SpanCorrection out;
  if (nodes.empty()) return out;
  std::vector<fusion::SpanFix> fixes;
  for (const auto& [t, s] : g.bootstrap_samples) {
    fusion::SpanFix f;
    f.t_s = t.seconds();
    f.misfit = fusion::alignment_misfit(a, s);
    f.variance = s.covariance.diagonal();
    fixes.push_back(f);
  }
  out.fixes = static_cast<int>(fixes.size());
  // A fix belongs to a frame within half a 10 Hz frame; the end joins the conditioned state
  // to within a centimetre.
  out.by_pose = fusion::smooth_span_corrections(nodes, fixes, a.E_R_G * (g.fix_correction_G + join_shift_G),
                                                1e-4, 0.05, options);
  double sum = 0.0;
  for (const auto& c : out.by_pose) {
    sum += c.squaredNorm();
    out.max_m = std::max(out.max_m, c.norm());
  }
  out.rms_m = std::sqrt(sum / static_cast<double>(out.by_pose.size()));
  return out;
}

}  // namespace livgo::pipeline
