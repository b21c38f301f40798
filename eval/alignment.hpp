#pragma once
// Bringing an estimate into the ground truth's frame: the exact change of ENU origin (when the
// two files declare different origins) and the Umeyama least-squares alignment.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy/enu_frame.hpp"
#include "eval/tum_io.hpp"

namespace livgo::eval {

enum class AlignMode {
  none,  // compare as given: what a georeferenced product promises
  se3,   // rotation + translation (evo -a)
  sim3,  // rotation + translation + scale (evo -as), for monocular-style scale drift
};

const char* to_string(AlignMode mode);
std::optional<AlignMode> parse_align_mode(const std::string& name);  // "none", "se3", "sim3"

// x -> scale * rotation * x + translation, applied to a pose as evo does: the position is
// scaled and moved, the orientation only rotated.
struct Similarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Isometry3d apply(const Eigen::Isometry3d& pose) const;
  std::vector<Eigen::Isometry3d> apply(const std::vector<Eigen::Isometry3d>& poses) const;
};

// The similarity that maps `from` onto `to` in the least-squares sense (Umeyama 1991, through
// Eigen::umeyama; the same estimator as evo's). none gives the identity, se3 fixes scale to 1.
// Throws Error when se3/sim3 get fewer than 3 points, or sim3 gets points that do not spread.
Similarity umeyama_alignment(const std::vector<Eigen::Vector3d>& from,
                             const std::vector<Eigen::Vector3d>& to, AlignMode mode);

// The rigid transform from the ENU frame at `from` to the ENU frame at `to`: positions exactly
// (through ECEF), orientations rotated by the rotation between the two frames' axes.
Eigen::Isometry3d enu_to_enu(const geo::Geodetic& from, const geo::Geodetic& to);

// `trajectory` re-expressed in the ENU frame at `origin` (its own origin must be set; the
// result carries `origin`). Positions go through ECEF point by point.
Trajectory express_at_origin(const Trajectory& trajectory, const geo::Geodetic& origin);

}  // namespace livgo::eval
