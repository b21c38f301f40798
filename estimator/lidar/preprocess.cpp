#include "estimator/lidar/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "estimator/lidar/voxel_key.hpp"

namespace livgo::lidar {

void PreprocessOptions::bind(ConfigSection& s) {
  s.field("max_range_m", max_range_m, "returns farther than this are dropped");
  s.field("point_stride", point_stride, "keep every n-th valid return");
  s.field("downsample_voxel_m", downsample_voxel_m, "voxel edge of the downsample, 0: off");
}

namespace {

// Of `candidates` (indices into positions), one per voxel: the one with the smallest draw.
// Nearest-to-centre or first-in-time would make the choice depend on where the return lies in
// the grid, which is the pattern the header warns about.
std::vector<size_t> one_per_voxel(const std::vector<Eigen::Vector3d>& positions,
                                  const std::vector<size_t>& candidates, double voxel_m,
                                  const Eigen::Vector3d& grid_offset) {
  // Open addressing over the candidates' own arrays (three allocations per scan instead of a
  // hash node per point): table slots hold the index of the voxel's current winner.
  const size_t n = candidates.size();
  std::vector<VoxelKey> keys(n);
  std::vector<uint64_t> draws(n);
  size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  const size_t mask = capacity - 1;
  std::vector<std::int64_t> winner(capacity, -1);
  for (size_t k = 0; k < n; ++k) {
    const size_t i = candidates[k];
    const Eigen::Vector3d cell = ((positions[i] + grid_offset) / voxel_m).array().floor();
    keys[k] = VoxelKey{static_cast<long long>(cell.x()), static_cast<long long>(cell.y()),
                       static_cast<long long>(cell.z())};
    draws[k] = splitmix64(i);
    for (size_t h = VoxelKeyHash{}(keys[k]) & mask;; h = (h + 1) & mask) {
      if (winner[h] < 0) {
        winner[h] = static_cast<std::int64_t>(k);
        break;
      }
      const size_t w = static_cast<size_t>(winner[h]);
      if (keys[w] == keys[k]) {
        if (draws[k] < draws[w]) winner[h] = static_cast<std::int64_t>(k);
        break;
      }
    }
  }
  std::vector<size_t> keep;
  keep.reserve(n);
  for (const std::int64_t w : winner) {
    if (w >= 0) keep.push_back(candidates[static_cast<size_t>(w)]);
  }
  std::sort(keep.begin(), keep.end());
  return keep;
}

std::vector<ScanPoint> subset(const std::vector<ScanPoint>& points,
                              const std::vector<size_t>& indices) {
  std::vector<ScanPoint> out;
  out.reserve(indices.size());
  for (const size_t i : indices) out.push_back(points[i]);
  return out;
}

std::vector<Eigen::Vector3d> positions_of(const std::vector<ScanPoint>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(p.position);
  return out;
}

}  // namespace

Eigen::Vector3d random_grid_offset(uint64_t seed, double voxel_m) {
  const auto unit = [](uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; };
  return voxel_m * Eigen::Vector3d(unit(splitmix64(3 * seed)),
                                   unit(splitmix64(3 * seed + 1)), unit(splitmix64(3 * seed + 2)));
}

std::vector<size_t> select_indices(const std::vector<Eigen::Vector3d>& positions,
                                   const PreprocessOptions& options,
                                   const Eigen::Vector3d& grid_offset) {
  const size_t stride = static_cast<size_t>(std::max(1, options.point_stride));
  std::vector<size_t> strided;
  strided.reserve(positions.size() / stride + 1);
  for (size_t i = 0; i < positions.size(); i += stride) strided.push_back(i);
  if (!(options.downsample_voxel_m > 0.0)) return strided;
  return one_per_voxel(positions, strided, options.downsample_voxel_m, grid_offset);
}

std::vector<ScanPoint> voxel_downsample(const std::vector<ScanPoint>& points, double voxel_m) {
  if (!(voxel_m > 0.0)) return points;
  std::vector<size_t> all(points.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  return subset(points, one_per_voxel(positions_of(points), all, voxel_m, Eigen::Vector3d::Zero()));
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
  return subset(valid, select_indices(positions_of(valid), options, Eigen::Vector3d::Zero()));
}

std::vector<ScanPoint> preprocess(const LidarScan& scan, const PreprocessOptions& options,
                                  PreprocessStats* stats) {
  std::vector<ScanPoint> out = select_points(valid_points(scan, options, stats), options);
  if (stats) stats->kept = out.size();
  return out;
}

}  // namespace livgo::lidar
