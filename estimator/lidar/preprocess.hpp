#pragma once
// LiDAR scan preprocessing: drop NaN returns, returns inside the blind distance or beyond the
// range limit, keep every n-th return, then voxel-downsample. The downsample keeps one real
// return per voxel rather than a centroid, so every kept point still has its own time and
// exact position; a centroid would mix returns taken at different moments of the sweep.
//
// The downsample grid matters on weak geometry. A grid fixed in the sensor frame imprints the
// same pattern (which returns survive, how densely) on every scan, and scans sharing a pattern
// match each other best when the sensor has not moved: over flat ground that dragged the
// odometry towards standing still. A grid fixed in the world at the predicted pose imprints
// the map's pattern instead and pulls towards the prediction. The estimator therefore shifts
// the grid by a fresh pseudo-random offset every scan, so no pattern persists from scan to
// scan.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/config.hpp"
#include "core/lidar.hpp"

namespace livgo::lidar {

// YAML section `lidar`.
struct PreprocessOptions {
  double blind_m = 0.5;        // not a key here: the Estimator takes rig.lidar.blind_m
  double max_range_m = 150.0;
  int point_stride = 1;        // keep every n-th valid return (FAST-LIVO2 point_filter_num)
  double downsample_voxel_m = 0.4;  // 0 disables downsampling
  void bind(ConfigSection& s);
};

// A return in the LiDAR frame with its time after the scan's start.
struct ScanPoint {
  Eigen::Vector3d position;
  double time_offset_s = 0.0;
  float intensity = 0.f;
};

struct PreprocessStats {
  size_t input = 0;
  size_t non_finite = 0;
  size_t out_of_range = 0;  // inside the blind distance or beyond max_range_m
  size_t kept = 0;          // after stride and downsampling
};

// Every valid return (finite, within the range limits), sorted by time offset.
std::vector<ScanPoint> valid_points(const LidarScan& scan, const PreprocessOptions& options,
                                    PreprocessStats* stats = nullptr);
// Indices (ascending) of the update's subset of `positions`: every n-th, then one per voxel
// of options.downsample_voxel_m, chosen at random (a hash of the index: deterministic, and
// uncorrelated with where the return lies in its voxel). Pass positions in the frame whose
// grid should be used: the estimator passes the valid returns placed in the world frame.
// `grid_offset` shifts the voxel grid (keys are floor((p + offset) / voxel)).
std::vector<size_t> select_indices(const std::vector<Eigen::Vector3d>& positions,
                                   const PreprocessOptions& options,
                                   const Eigen::Vector3d& grid_offset);
// A deterministic pseudo-random offset in [0, voxel_m)^3 for scan number `seed`.
Eigen::Vector3d random_grid_offset(uint64_t seed, double voxel_m);
// select_indices over the points' own (sensor-frame) positions: for scans taken at rest, such
// as the inputs of `livgo lidar register`.
std::vector<ScanPoint> select_points(const std::vector<ScanPoint>& valid,
                                     const PreprocessOptions& options);
// valid_points then select_points.
std::vector<ScanPoint> preprocess(const LidarScan& scan, const PreprocessOptions& options,
                                  PreprocessStats* stats = nullptr);

// One return per voxel of edge `voxel_m`, chosen as select_indices does; input order kept.
std::vector<ScanPoint> voxel_downsample(const std::vector<ScanPoint>& points, double voxel_m);

}  // namespace livgo::lidar
