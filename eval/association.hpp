#pragma once
// Pairs estimate poses with ground-truth poses by time.
//
// Rule (chosen here; evo matches each pose to the single nearest stamp instead): an estimate
// pose at t is matched
//   1. by interpolation when the ground truth has a pose at or before t and one at or after t,
//      both within max_dt of t (linear position, slerp rotation); a pose exactly at t is used
//      as is. So interpolation never bridges a ground-truth gap wider than 2 max_dt;
//   2. otherwise to the nearest ground-truth pose when that is within max_dt (evo's rule; this
//      is what happens at the ends of the ground truth and at the edge of its gaps);
//   3. otherwise not at all (outside the ground-truth span or inside a gap).
// At 100 Hz ground truth and the default 10 ms every pose inside the span is interpolated, so
// a timing offset between the two clocks does not show up as trajectory error.
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/time.hpp"
#include "eval/tum_io.hpp"

namespace livgo::eval {

struct AssociationOptions {
  double max_dt_s = 0.01;  // the largest time difference to a ground-truth pose that is used
};

// Matched pairs, in estimate order. All vectors have the same length.
struct MatchedPoses {
  std::vector<Time> times;             // the estimate's stamps
  std::vector<Eigen::Isometry3d> gt;   // ground truth at those stamps
  std::vector<Eigen::Isometry3d> est;  // the estimate poses as read
  std::vector<size_t> est_index;       // index of each pair's pose in the estimate trajectory
  size_t interpolated = 0;             // pairs matched by rule 1 (the rest by rule 2)

  size_t size() const { return times.size(); }
};

struct GroundTruthSample {
  Eigen::Isometry3d pose;
  bool interpolated = false;
};

// The ground truth at t by the rule above; nullopt when t is not matched. gt must have
// strictly increasing times (read_tum guarantees it).
std::optional<GroundTruthSample> ground_truth_at(const std::vector<StampedPose>& gt, Time t,
                                                 const AssociationOptions& options);

MatchedPoses associate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                       const AssociationOptions& options);

}  // namespace livgo::eval
