#pragma once
// LiDAR scan preprocessing: drop NaN returns, returns inside the blind distance or beyond the
// range limit, keep every n-th return, then voxel-downsample. The downsample keeps one real
// return per voxel (the one nearest the voxel centre) rather than a centroid, so every kept
// point still has its own time for undistortion; a centroid would mix returns taken at
// different moments of the sweep.
#include <Eigen/Core>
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
// The update's subset of valid points: every n-th, then voxel-downsampled; time order kept.
std::vector<ScanPoint> select_points(const std::vector<ScanPoint>& valid,
                                     const PreprocessOptions& options);
// valid_points then select_points.
std::vector<ScanPoint> preprocess(const LidarScan& scan, const PreprocessOptions& options,
                                  PreprocessStats* stats = nullptr);

// One point per voxel of edge `voxel_m`: the one nearest the voxel centre. Input order of the
// survivors is kept.
std::vector<ScanPoint> voxel_downsample(const std::vector<ScanPoint>& points, double voxel_m);

}  // namespace livgo::lidar
