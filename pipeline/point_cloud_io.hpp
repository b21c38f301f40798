#pragma once
// Point-cloud files through PCL's readers and writers, behind a PCL-free header.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace livgo::pipeline {

// x y z of a .ply or .pcd file (by extension). Throws InputError naming the file when it
// cannot be read, has no x/y/z fields or holds no finite point.
std::vector<Eigen::Vector3d> read_point_cloud(const std::string& path);

// Binary little-endian PLY with x y z (float), intensity (float) and, when `gps_times` is not
// empty, gps_time (double, GPS seconds since 1980-01-06; one per point).
void write_ply(const std::string& path, const std::vector<Eigen::Vector3f>& points,
               const std::vector<float>& intensities, const std::vector<double>& gps_times = {});

}  // namespace livgo::pipeline
