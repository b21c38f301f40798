#pragma once
// A 4x4 transform written as 16 numbers, row by row (the scan pair's T_target_source.txt).
#include <Eigen/Geometry>
#include <fstream>
#include <string>

namespace livgo::test {

inline Eigen::Isometry3d read_matrix(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

}  // namespace livgo::test
