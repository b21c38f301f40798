#include "eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/lie.hpp"

namespace livgo::eval {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double rotation_angle_deg(const Eigen::Matrix3d& R) { return so3::log(R).norm() * kRadToDeg; }

double median_of(std::vector<double>& values) {
  const size_t n = values.size(), mid = n / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (n % 2 == 1) return upper;
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

std::vector<Eigen::Vector3d> positions(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(poses.size());
  for (const auto& pose : poses) out.push_back(pose.translation());
  return out;
}

double path_length(const std::vector<Eigen::Isometry3d>& poses) {
  double length = 0.0;
  for (size_t i = 1; i < poses.size(); ++i) {
    length += (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return length;
}

bool same_origin(const geo::Geodetic& a, const geo::Geodetic& b) {
  return a.latitude_deg == b.latitude_deg && a.longitude_deg == b.longitude_deg &&
         a.height_m == b.height_m;
}

// The estimate in the ground truth's ENU frame, and how that was decided.
Trajectory reconcile_origins(const Trajectory& gt, const Trajectory& est, OriginHandling& how) {
  if (gt.enu_origin && est.enu_origin) {
    if (same_origin(*gt.enu_origin, *est.enu_origin)) {
      how = OriginHandling::same;
      return est;
    }
    how = OriginHandling::reexpressed;
    return express_at_origin(est, *gt.enu_origin);
  }
  how = (gt.enu_origin || est.enu_origin) ? OriginHandling::assumed : OriginHandling::same;
  return est;
}

}  // namespace

ErrorStats error_stats(std::vector<double> values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  const double n = static_cast<double>(values.size());
  double sum = 0.0, sum_sq = 0.0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;  // two-pass, so a tiny spread around a large mean stays exact
  for (double v : values) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  s.median = median_of(values);
  return s;
}

std::vector<double> translation_errors(const std::vector<Eigen::Isometry3d>& gt,
                                       const std::vector<Eigen::Isometry3d>& est) {
  std::vector<double> errors(gt.size());
  for (size_t i = 0; i < gt.size(); ++i) {
    errors[i] = (gt[i].translation() - est[i].translation()).norm();
  }
  return errors;
}

std::vector<double> rotation_errors_deg(const std::vector<Eigen::Isometry3d>& gt,
                                        const std::vector<Eigen::Isometry3d>& est) {
  std::vector<double> errors(gt.size());
  for (size_t i = 0; i < gt.size(); ++i) {
    errors[i] = rotation_angle_deg(gt[i].linear().transpose() * est[i].linear());
  }
  return errors;
}

std::vector<std::pair<size_t, size_t>> segment_pairs_by_path(
    const std::vector<Eigen::Isometry3d>& gt, double delta_m) {
  std::vector<size_t> boundaries;
  double path = 0.0;
  for (size_t i = 1; i < gt.size(); ++i) {
    path += (gt[i].translation() - gt[i - 1].translation()).norm();
    if (path >= delta_m) {
      boundaries.push_back(i);
      path = 0.0;
    }
  }
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t k = 1; k < boundaries.size(); ++k)
    pairs.emplace_back(boundaries[k - 1], boundaries[k]);
  return pairs;
}

RpeResult relative_pose_error(const std::vector<Eigen::Isometry3d>& gt,
                              const std::vector<Eigen::Isometry3d>& est, double delta_m) {
  RpeResult result;
  result.delta_m = delta_m;
  std::vector<double> translation, rotation;
  for (const auto& [i, j] : segment_pairs_by_path(gt, delta_m)) {
    const Eigen::Isometry3d E = (gt[i].inverse() * gt[j]).inverse() * (est[i].inverse() * est[j]);
    translation.push_back(E.translation().norm());
    rotation.push_back(rotation_angle_deg(E.linear()));
  }
  result.pairs = translation.size();
  result.translation_m = error_stats(std::move(translation));
  result.rotation_deg = error_stats(std::move(rotation));
  return result;
}

Coverage coverage(const std::vector<StampedPose>& est, const std::vector<size_t>& matched_index) {
  Coverage c;
  c.estimate_poses = est.size();
  c.matched_poses = matched_index.size();
  if (est.empty()) return c;
  c.count_fraction = static_cast<double>(c.matched_poses) / static_cast<double>(c.estimate_poses);
  c.estimate_span_s = diff_seconds(est.back().time, est.front().time);
  for (size_t k = 1; k < matched_index.size(); ++k) {
    const size_t a = matched_index[k - 1], b = matched_index[k];
    if (b == a + 1) c.matched_span_s += diff_seconds(est[b].time, est[a].time);
  }
  c.time_fraction =
      c.estimate_span_s > 0.0 ? c.matched_span_s / c.estimate_span_s : c.count_fraction;
  return c;
}

EnuError enu_error(const std::vector<Eigen::Isometry3d>& gt,
                   const std::vector<Eigen::Isometry3d>& est) {
  EnuError e;
  if (gt.empty()) return e;
  double horizontal_sq = 0.0, vertical_sq = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Vector3d d = est[i].translation() - gt[i].translation();
    const double h_sq = d.head<2>().squaredNorm();
    horizontal_sq += h_sq;
    vertical_sq += d.z() * d.z();
    e.horizontal_max_m = std::max(e.horizontal_max_m, std::sqrt(h_sq));
    e.vertical_max_m = std::max(e.vertical_max_m, std::fabs(d.z()));
  }
  const double n = static_cast<double>(gt.size());
  e.horizontal_rmse_m = std::sqrt(horizontal_sq / n);
  e.vertical_rmse_m = std::sqrt(vertical_sq / n);
  e.rmse_3d_m = std::sqrt((horizontal_sq + vertical_sq) / n);
  return e;
}

EvalResult evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& options) {
  EvalResult r;
  r.options = options;
  r.gt_origin = gt.enu_origin;
  r.est_origin = est.enu_origin;
  const Trajectory est_in_gt_frame = reconcile_origins(gt, est, r.origin_handling);
  const MatchedPoses matched = associate(gt.poses, est_in_gt_frame.poses, options.association);
  if (matched.size() == 0) {
    throw Error("no estimate pose lies within max-dt (" +
                std::to_string(options.association.max_dt_s) +
                " s) of the ground truth: do the two files use the same time scale?");
  }
  r.matched = matched.size();
  r.interpolated = matched.interpolated;
  r.alignment = umeyama_alignment(positions(matched.est), positions(matched.gt), options.align);
  const std::vector<Eigen::Isometry3d> aligned = r.alignment.apply(matched.est);

  r.gt_path_length_m = path_length(matched.gt);
  r.coverage = coverage(est_in_gt_frame.poses, matched.est_index);
  r.ate_translation_m = error_stats(translation_errors(matched.gt, aligned));
  r.ate_rotation_deg = error_stats(rotation_errors_deg(matched.gt, aligned));
  r.enu_unaligned = enu_error(matched.gt, matched.est);
  for (double delta : options.rpe_deltas_m) {
    r.rpe.push_back(relative_pose_error(matched.gt, aligned, delta));
  }
  return r;
}

}  // namespace livgo::eval
