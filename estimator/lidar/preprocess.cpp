#include "estimator/lidar/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace livgo::lidar {

void PreprocessOptions::bind(ConfigSection& s) {
  s.field("max_range_m", max_range_m, "returns farther than this are dropped");
  s.field("point_stride", point_stride, "keep every n-th valid return");
  s.field("downsample_voxel_m", downsample_voxel_m, "voxel edge of the downsample, 0: off");
}

namespace {

struct VoxelKey {
  int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    return static_cast<size_t>((k.x * 73856093) ^ (k.y * 19349663) ^ (k.z * 83492791));
  }
};

}  // namespace

std::vector<ScanPoint> voxel_downsample(const std::vector<ScanPoint>& points, double voxel_m) {
  if (!(voxel_m > 0.0)) return points;
  // voxel -> (index of the best point, its squared distance to the voxel centre)
  std::unordered_map<VoxelKey, std::pair<size_t, double>, VoxelKeyHash> best;
  best.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d cell = (points[i].position / voxel_m).array().floor();
    const VoxelKey key{static_cast<int64_t>(cell.x()), static_cast<int64_t>(cell.y()),
                       static_cast<int64_t>(cell.z())};
    const double d2 = (points[i].position - (cell.array() + 0.5).matrix() * voxel_m).squaredNorm();
    auto [it, inserted] = best.try_emplace(key, i, d2);
    if (!inserted && d2 < it->second.second) it->second = {i, d2};
  }
  std::vector<size_t> keep;
  keep.reserve(best.size());
  for (const auto& entry : best) keep.push_back(entry.second.first);
  std::sort(keep.begin(), keep.end());
  std::vector<ScanPoint> out;
  out.reserve(keep.size());
  for (size_t i : keep) out.push_back(points[i]);
  return out;
}

std::vector<ScanPoint> valid_points(const LidarScan& scan, const PreprocessOptions& options,
                                    PreprocessStats* stats) {
  PreprocessStats s;
  s.input = scan.points.size();
  const double blind2 = options.blind_m * options.blind_m;
  const double max2 = options.max_range_m * options.max_range_m;
  std::vector<ScanPoint> valid;
  valid.reserve(scan.points.size());
  bool sorted = true;
  for (const LidarPoint& p : scan.points) {
    const Eigen::Vector3d v(p.x, p.y, p.z);
    if (!v.allFinite() || !std::isfinite(p.time_offset) || p.time_offset < 0.f) {
      ++s.non_finite;
      continue;
    }
    const double r2 = v.squaredNorm();
    if (r2 < blind2 || r2 > max2) {
      ++s.out_of_range;
      continue;
    }
    sorted = sorted && (valid.empty() || valid.back().time_offset_s <= p.time_offset);
    valid.push_back(ScanPoint{v, static_cast<double>(p.time_offset), p.intensity});
  }
  // Most drivers already deliver returns in time order; sort only when they do not.
  if (!sorted) {
    std::stable_sort(valid.begin(), valid.end(), [](const ScanPoint& a, const ScanPoint& b) {
      return a.time_offset_s < b.time_offset_s;
    });
  }
  s.kept = valid.size();
  if (stats) *stats = s;
  return valid;
}

std::vector<ScanPoint> select_points(const std::vector<ScanPoint>& valid,
                                     const PreprocessOptions& options) {
  const size_t stride = static_cast<size_t>(std::max(1, options.point_stride));
  std::vector<ScanPoint> strided;
  const std::vector<ScanPoint>* input = &valid;
  if (stride > 1) {
    strided.reserve(valid.size() / stride + 1);
    for (size_t i = 0; i < valid.size(); i += stride) strided.push_back(valid[i]);
    input = &strided;
  }
  // voxel_downsample keeps input order, so the result stays time-sorted.
  return voxel_downsample(*input, options.downsample_voxel_m);
}

std::vector<ScanPoint> preprocess(const LidarScan& scan, const PreprocessOptions& options,
                                  PreprocessStats* stats) {
  std::vector<ScanPoint> out = select_points(valid_points(scan, options, stats), options);
  if (stats) stats->kept = out.size();
  return out;
}

}  // namespace livgo::lidar
