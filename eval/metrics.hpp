#pragma once
// Trajectory metrics on matched pose pairs: absolute trajectory error (ATE), relative pose error
// (RPE) over path-length segments, coverage, and the absolute ENU error without alignment.
// No I/O here: inputs are trajectories in memory, outputs plain structs (report.hpp prints).
//
// Conventions follow evo (evo_ape / evo_rpe, Grupp 2017):
// - ATE translation: |p_gt - p_est_aligned| per pair (evo_ape --pose_relation trans_part);
//   rotation: angle of R_gt^T R_est_aligned in degrees (evo_ape --pose_relation angle_deg).
// - Statistics: RMSE, mean, median (mean of the two middle values for an even count), max,
//   min and the population standard deviation (numpy's np.std), as evo prints them.
// - RPE: evo_rpe --delta D --delta_unit m (all_pairs off): walking the matched ground-truth
//   poses, a pose is a segment boundary when the path accumulated since the previous boundary
//   reaches D (>= D, then the count restarts at 0); consecutive boundaries form the pairs, so
//   the first boundary is the first pose where the path reaches D, as in evo. Error of a pair
//   (i, j): E = (T_gt_i^-1 T_gt_j)^-1 (T_est_i^-1 T_est_j); translation |t(E)|, rotation angle
//   of R(E) in degrees. The estimate is the aligned one (evo_rpe -a / -as); rigid alignment
//   leaves RPE unchanged, sim3 rescales it.
// Where livgo differs from evo:
// - Association interpolates the ground truth (see association.hpp); evo takes the nearest stamp.
// - The default alignment of `livgo eval` is se3 (evo_ape's default is none); the unaligned
//   ENU error is always reported next to it.
// - An RPE delta whose segments do not fit (fewer than 2 boundaries) is reported with 0 pairs
//   instead of failing.
// - Coverage and the unaligned ENU error are livgo additions.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "eval/alignment.hpp"
#include "eval/association.hpp"
#include "eval/tum_io.hpp"

namespace livgo::eval {

struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  double min = 0.0;
  double std = 0.0;  // population standard deviation
};

// All zeros for an empty input.
ErrorStats error_stats(std::vector<double> values);

// Per-pair ATE terms of equally long pose lists.
std::vector<double> translation_errors(const std::vector<Eigen::Isometry3d>& gt,
                                       const std::vector<Eigen::Isometry3d>& est);
std::vector<double> rotation_errors_deg(const std::vector<Eigen::Isometry3d>& gt,
                                        const std::vector<Eigen::Isometry3d>& est);

// Index pairs of the RPE segments of length delta_m along the ground-truth path (evo rule above).
std::vector<std::pair<size_t, size_t>> segment_pairs_by_path(
    const std::vector<Eigen::Isometry3d>& gt, double delta_m);

struct RpeResult {
  double delta_m = 0.0;
  size_t pairs = 0;  // 0: the trajectory is too short for this delta (skipped)
  ErrorStats translation_m;
  ErrorStats rotation_deg;
};

RpeResult relative_pose_error(const std::vector<Eigen::Isometry3d>& gt,
                              const std::vector<Eigen::Isometry3d>& est, double delta_m);

// How much of the estimate could be evaluated.
struct Coverage {
  size_t estimate_poses = 0;
  size_t matched_poses = 0;
  double count_fraction = 0.0;   // matched_poses / estimate_poses
  double estimate_span_s = 0.0;  // last minus first estimate stamp
  // Sum of the intervals between consecutive estimate poses that are both matched: a gap in
  // the ground truth inside the estimate's span counts as uncovered.
  double matched_span_s = 0.0;
  double time_fraction = 0.0;  // matched_span_s / estimate_span_s (count_fraction if span 0)
};

Coverage coverage(const std::vector<StampedPose>& est, const std::vector<size_t>& matched_index);

// The error in the ground truth's ENU axes, without any alignment.
struct EnuError {
  double horizontal_rmse_m = 0.0;  // sqrt(mean(dE^2 + dN^2))
  double vertical_rmse_m = 0.0;    // sqrt(mean(dU^2))
  double rmse_3d_m = 0.0;
  double horizontal_max_m = 0.0;
  double vertical_max_m = 0.0;  // largest |dU|
};

EnuError enu_error(const std::vector<Eigen::Isometry3d>& gt,
                   const std::vector<Eigen::Isometry3d>& est);

struct EvalOptions {
  AssociationOptions association;
  AlignMode align = AlignMode::se3;
  std::vector<double> rpe_deltas_m{1.0, 10.0, 100.0};
};

// How the two ENU frames were reconciled.
enum class OriginHandling {
  same,         // equal origins (or neither file declares one)
  reexpressed,  // different origins: the estimate was moved into the ground truth's frame
  assumed,      // only one file declares an origin: both taken to be in the same frame
};

struct EvalResult {
  EvalOptions options;
  OriginHandling origin_handling = OriginHandling::same;
  std::optional<geo::Geodetic> gt_origin, est_origin;
  Similarity alignment;
  size_t matched = 0;
  size_t interpolated = 0;
  double gt_path_length_m = 0.0;  // along the matched ground-truth poses
  Coverage coverage;
  ErrorStats ate_translation_m;
  ErrorStats ate_rotation_deg;
  EnuError enu_unaligned;
  std::vector<RpeResult> rpe;
};

// The whole evaluation: origins, association, alignment, metrics. Throws Error when no estimate
// pose matches the ground truth or there are too few matches for the alignment.
EvalResult evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& options);

}  // namespace livgo::eval
