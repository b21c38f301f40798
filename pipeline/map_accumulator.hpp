#pragma once
// The run's point map for map.ply: undistorted frame points in G, thinned to one point per
// voxel (the first one seen) so memory follows the mapped volume, not the log length.
// (The mapping issue's GlobalMap with colour and OctoMap will replace it.)
#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/flat_key_set.hpp"

namespace livgo::pipeline {

class MapAccumulator {
 public:
  MapAccumulator(double voxel_m, size_t max_points);
  // `gps_time`: the frame's scan end (its points are undistorted to it), LIVO GPS seconds.
  void add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& intensities,
           double gps_time);
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const std::vector<float>& intensities() const { return intensities_; }
  // One time per point, expanded from one per frame (points arrive frame by frame, so memory
  // per point stays at position + intensity).
  std::vector<double> times() const;
  bool full() const { return points_.size() >= max_points_; }
  // The points of each frame: [first, end) of points(), and the frame's time.
  struct FrameSpan {
    size_t first = 0, end = 0;
    double gps_time = 0.0;
  };
  std::vector<FrameSpan> frames() const;
  // Moves points [first, end) (a frame's, after the run: the voxel thinning is not redone).
  template <class F>
  void transform_points(size_t first, size_t end, F&& f) {
    for (size_t i = first; i < end && i < points_.size(); ++i) points_[i] = f(points_[i]);
  }

 private:
  double voxel_m_;
  size_t max_points_;
  FlatKeySet occupied_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<float> intensities_;
  std::vector<std::pair<size_t, double>> frame_starts_;  // first point index, time
};

}  // namespace livgo::pipeline
