#include "pipeline/map_accumulator.hpp"

#include <algorithm>
#include <cmath>

namespace livgo::pipeline {

MapAccumulator::MapAccumulator(double voxel_m, size_t max_points)
    : voxel_m_(voxel_m), max_points_(max_points) {}

namespace {
// 21 bits per axis: +-1 million voxels around the origin, ample for a session's map.
uint64_t voxel_key(const Eigen::Vector3f& p, double voxel) {
  auto axis = [voxel](float v) {
    return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / voxel)) + (1 << 20)) &
           0x1FFFFF;
  };
  return axis(p.x()) | (axis(p.y()) << 21) | (axis(p.z()) << 42);
}
}  // namespace

void MapAccumulator::add(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<float>& intensities, double gps_time) {
  const size_t first = points_.size();
  for (size_t i = 0; i < points.size() && !full(); ++i) {
    if (!points[i].allFinite()) continue;
    if (voxel_m_ > 0.0) {
      if (!occupied_.insert(voxel_key(points[i], voxel_m_))) continue;
    }
    points_.push_back(points[i]);
    intensities_.push_back(i < intensities.size() ? intensities[i] : 0.f);
  }
  if (points_.size() > first) frame_starts_.emplace_back(first, gps_time);
}

std::vector<MapAccumulator::FrameSpan> MapAccumulator::frames() const {
  std::vector<FrameSpan> out;
  out.reserve(frame_starts_.size());
  for (size_t f = 0; f < frame_starts_.size(); ++f) {
    const size_t end = f + 1 < frame_starts_.size() ? frame_starts_[f + 1].first : points_.size();
    out.push_back({frame_starts_[f].first, end, frame_starts_[f].second});
  }
  return out;
}

std::vector<double> MapAccumulator::times() const {
  std::vector<double> out(points_.size(), 0.0);
  for (const FrameSpan& f : frames()) {
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(f.first),
              out.begin() + static_cast<std::ptrdiff_t>(f.end), f.gps_time);
  }
  return out;
}

}  // namespace livgo::pipeline
