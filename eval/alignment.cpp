#include "eval/alignment.hpp"

#include <Eigen/Geometry>

#include "core/error.hpp"

namespace livgo::eval {

namespace {

Eigen::Matrix3Xd as_matrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  return m;
}

}  // namespace

const char* to_string(AlignMode mode) {
  switch (mode) {
    case AlignMode::none:
      return "none";
    case AlignMode::se3:
      return "se3";
    case AlignMode::sim3:
      return "sim3";
  }
  return "none";
}

std::optional<AlignMode> parse_align_mode(const std::string& name) {
  for (AlignMode mode : {AlignMode::none, AlignMode::se3, AlignMode::sim3}) {
    if (name == to_string(mode)) return mode;
  }
  return std::nullopt;
}

Eigen::Isometry3d Similarity::apply(const Eigen::Isometry3d& pose) const {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation * pose.linear();
  out.translation() = scale * rotation * pose.translation() + translation;
  return out;
}

std::vector<Eigen::Isometry3d> Similarity::apply(
    const std::vector<Eigen::Isometry3d>& poses) const {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(poses.size());
  for (const auto& pose : poses) out.push_back(apply(pose));
  return out;
}

Similarity umeyama_alignment(const std::vector<Eigen::Vector3d>& from,
                             const std::vector<Eigen::Vector3d>& to, AlignMode mode) {
  if (from.size() != to.size()) throw Error("alignment: point sets of different sizes");
  if (mode == AlignMode::none) return Similarity{};
  if (from.size() < 3) {
    throw Error("alignment: " + std::string(to_string(mode)) +
                " needs at least 3 matched poses, got " + std::to_string(from.size()));
  }
  const Eigen::Matrix3Xd src = as_matrix(from), dst = as_matrix(to);
  if (mode == AlignMode::sim3) {
    const double spread = (src.colwise() - src.rowwise().mean()).squaredNorm();
    if (!(spread > 1e-18)) throw Error("alignment: sim3 needs estimate positions that move");
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, mode == AlignMode::sim3);
  Similarity s;
  s.scale = mode == AlignMode::sim3 ? T.block<3, 3>(0, 0).col(0).norm() : 1.0;
  s.rotation = T.block<3, 3>(0, 0) / s.scale;
  s.translation = T.block<3, 1>(0, 3);
  return s;
}

Eigen::Isometry3d enu_to_enu(const geo::Geodetic& from, const geo::Geodetic& to) {
  const geo::EnuFrame a(from), b(to);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = b.rotation_from_ecef() * a.rotation_from_ecef().transpose();
  T.translation() = b.from_ecef(a.origin_ecef());
  return T;
}

Trajectory express_at_origin(const Trajectory& trajectory, const geo::Geodetic& origin) {
  if (!trajectory.enu_origin) throw Error("re-expressing a trajectory that has no ENU origin");
  const geo::EnuFrame from(*trajectory.enu_origin), to(origin);
  const Eigen::Quaterniond rotation(enu_to_enu(*trajectory.enu_origin, origin).linear());
  Trajectory out;
  out.enu_origin = origin;
  out.poses.reserve(trajectory.poses.size());
  for (const StampedPose& p : trajectory.poses) {
    StampedPose q = p;
    q.position = to.from_ecef(from.to_ecef(p.position));
    q.orientation = (rotation * p.orientation).normalized();
    out.poses.push_back(q);
  }
  return out;
}

}  // namespace livgo::eval
