#include "estimator/lidar/undistortion.hpp"

#include <algorithm>

#include "core/lie.hpp"

namespace livgo::lidar {

std::vector<Eigen::Vector3d> undistort(const std::vector<ScanPoint>& points, Time scan_start,
                                       const std::vector<MotionSample>& motion,
                                       const Eigen::Matrix3d& end_R, const Eigen::Vector3d& end_p,
                                       const Eigen::Isometry3d& imu_T_lidar) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  const Eigen::Matrix3d end_R_t = end_R.transpose();
  if (motion.empty()) {
    for (const auto& pt : points) out.push_back(imu_T_lidar * pt.position);
    return out;
  }
  // Sample times relative to the scan start, for a cheap search per point.
  std::vector<double> sample_t(motion.size());
  for (size_t i = 0; i < motion.size(); ++i) sample_t[i] = diff_seconds(motion[i].t, scan_start);

  size_t segment = 0;
  for (const auto& pt : points) {
    const double t = pt.time_offset_s;
    // Points are mostly time-sorted: advance the segment, fall back to a search otherwise.
    if (segment + 1 < motion.size() && sample_t[segment + 1] <= t) {
      while (segment + 1 < motion.size() && sample_t[segment + 1] <= t) ++segment;
    } else if (sample_t[segment] > t) {
      const auto it = std::upper_bound(sample_t.begin(), sample_t.end(), t);
      segment = it == sample_t.begin() ? 0 : static_cast<size_t>(it - sample_t.begin()) - 1;
    }
    const MotionSample& m = motion[segment];
    const double dt = t - sample_t[segment];
    const Eigen::Matrix3d R = m.R * so3::exp(m.gyro * dt);
    const Eigen::Vector3d p = m.p + m.v * dt + 0.5 * m.accel_world * dt * dt;
    const Eigen::Vector3d p_imu = imu_T_lidar * pt.position;
    out.push_back(end_R_t * (R * p_imu + p - end_p));
  }
  return out;
}

}  // namespace livgo::lidar
