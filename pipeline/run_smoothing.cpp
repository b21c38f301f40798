#include "pipeline/run_smoothing.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace livgo::pipeline {

namespace {
bool same_time(double a, double b) { return std::abs(a - b) < 1e-6; }
}  // namespace

RunSmoothing apply_smoothing(const std::vector<esikf::State>& smoothed,
                             eval::Trajectory& trajectory, MapAccumulator& map) {
  RunSmoothing out;
  if (smoothed.empty()) return out;
  // Pose k's correction as a rigid motion of G: x' = dR (x - p) + p'.
  struct Motion {
    double t = 0.0;
    Eigen::Matrix3d dR;
    Eigen::Vector3d p, p_smoothed;
  };
  std::vector<Motion> motions;
  double sum = 0.0;
  size_t s = 0;
  for (auto& pose : trajectory.poses) {
    const double t = pose.time.seconds();
    while (s < smoothed.size() && smoothed[s].t.seconds() < t - 1e-6) ++s;
    if (s == smoothed.size()) break;
    if (!same_time(smoothed[s].t.seconds(), t)) continue;
    const esikf::State& x = smoothed[s];
    const Eigen::Matrix3d R = pose.orientation.toRotationMatrix();
    Motion m{t, x.R * R.transpose(), pose.position, x.p};
    motions.push_back(m);
    const double d = (x.p - pose.position).norm();
    sum += d * d;
    out.position_max_m = std::max(out.position_max_m, d);
    out.rotation_max_deg =
        std::max(out.rotation_max_deg, Eigen::AngleAxisd(m.dR).angle() * 57.29577951308232);
    if (out.poses == 0) out.first_change_G = x.p - pose.position;
    pose.position = x.p;
    pose.orientation = Eigen::Quaterniond(x.R).normalized();
    ++out.poses;
  }
  if (out.poses) out.position_rms_m = std::sqrt(sum / static_cast<double>(out.poses));
  size_t k = 0;
  for (const auto& f : map.frames()) {
    while (k < motions.size() && motions[k].t < f.gps_time - 1e-6) ++k;
    if (k == motions.size()) break;
    if (!same_time(motions[k].t, f.gps_time)) continue;
    const Eigen::Matrix3f dR = motions[k].dR.cast<float>();
    const Eigen::Vector3f p = motions[k].p.cast<float>();
    const Eigen::Vector3f q = motions[k].p_smoothed.cast<float>();
    map.transform_points(f.first, f.end, [&](const Eigen::Vector3f& x) { return Eigen::Vector3f(dR * (x - p) + q); });
    ++out.map_frames;
  }
  return out;
}

}  // namespace livgo::pipeline
