// The real scan pair against an independent solver. The pair's reference transform
// (../shared/data/lidar/scan_pair/T_target_source.txt, from small_gicp's example data, whose own
// tests accept 2.5 deg) is not a fixed point of standard registration: PCL's point-to-plane ICP
// and GICP started exactly at it move 0.15-0.3 deg away, mostly in roll, as livgo does from the
// identity. So livgo's result is checked here against PCL's solutions to the tolerance
// (3 cm, 0.1 deg), and the distance of all three from the reference is printed. PCL stays in
// this file: its registration headers are heavy and only this test needs them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <iostream>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include "core/lie.hpp"
#include "estimator/lidar/registration.hpp"
#include "pipeline/point_cloud_io.hpp"
#include "tests/pipeline/matrix_file.hpp"
#include "tests/test_data.hpp"

namespace livgo {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using NormalCloud = pcl::PointCloud<pcl::PointNormal>;

using test::read_matrix;

Cloud::Ptr downsampled(const std::vector<Eigen::Vector3d>& points, float leaf_m) {
  Cloud::Ptr raw(new Cloud);
  for (const auto& p : points) raw->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(leaf_m, leaf_m, leaf_m);
  grid.setInputCloud(raw);
  Cloud::Ptr out(new Cloud);
  grid.filter(*out);
  return out;
}

NormalCloud::Ptr with_normals(const Cloud::Ptr& cloud) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setKSearch(20);
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  NormalCloud joined;
  pcl::concatenateFields(*cloud, normals, joined);
  NormalCloud::Ptr out(new NormalCloud);
  for (const auto& p : joined) {
    if (std::isfinite(p.normal_x)) out->push_back(p);
  }
  return out;
}

struct Difference {
  double translation_m;
  Eigen::Vector3d rotation_deg;  // rotation vector of a^-1 b, in a's source frame
};

Difference difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Isometry3d e = a.inverse() * b;
  return {e.translation().norm(), so3::log(e.linear()) * 180.0 / M_PI};
}

void print(const std::string& name, const Difference& d) {
  std::cout << "  " << name << ": " << d.translation_m << " m, " << d.rotation_deg.norm()
            << " deg (rotation vector " << d.rotation_deg.transpose() << " deg)\n";
}

TEST(ScanPairCrossCheck, LivgoAgreesWithPclPointToPlaneAndGicp) {
  LIVGO_REQUIRE_SHARED_DATA("lidar/scan_pair/source.ply");
  const auto source = pipeline::read_point_cloud(test::shared_data("lidar/scan_pair/source.ply"));
  const auto target = pipeline::read_point_cloud(test::shared_data("lidar/scan_pair/target.ply"));
  const Eigen::Isometry3d reference =
      read_matrix(test::shared_data("lidar/scan_pair/T_target_source.txt"));

  const lidar::RegistrationResult livgo =
      lidar::register_scan(source, target, Eigen::Isometry3d::Identity(),
                           lidar::RegistrationOptions{}, lidar::VoxelMapOptions{},
                           lidar::PointToPlaneOptions{});
  ASSERT_TRUE(livgo.converged);

  // PCL at a 0.1 m leaf (finer than livgo's 0.2 m source voxels: its own discretisation error
  // is then the smaller one), started at the reference, tight convergence.
  const Cloud::Ptr s = downsampled(source, 0.1f), t = downsampled(target, 0.1f);
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  icp.setInputSource(with_normals(s));
  icp.setInputTarget(with_normals(t));
  icp.setMaxCorrespondenceDistance(0.3);
  icp.setMaximumIterations(200);
  icp.setTransformationEpsilon(1e-12);
  icp.setEuclideanFitnessEpsilon(1e-12);
  NormalCloud icp_aligned;
  icp.align(icp_aligned, reference.matrix().cast<float>());
  ASSERT_TRUE(icp.hasConverged());
  const Eigen::Isometry3d point_to_plane(icp.getFinalTransformation().cast<double>());

  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setInputSource(s);
  gicp.setInputTarget(t);
  gicp.setMaxCorrespondenceDistance(0.5);
  gicp.setMaximumIterations(100);
  gicp.setTransformationEpsilon(1e-10);
  gicp.setRotationEpsilon(1e-10);
  Cloud gicp_aligned;
  gicp.align(gicp_aligned, reference.matrix().cast<float>());
  ASSERT_TRUE(gicp.hasConverged());
  const Eigen::Isometry3d generalized(gicp.getFinalTransformation().cast<double>());

  std::cout << "from the reference:\n";
  print("livgo (identity start)", difference(reference, livgo.target_T_source));
  print("PCL point-to-plane ICP (reference start)", difference(reference, point_to_plane));
  print("PCL GICP (reference start)", difference(reference, generalized));
  const Difference to_icp = difference(point_to_plane, livgo.target_T_source);
  const Difference to_gicp = difference(generalized, livgo.target_T_source);
  std::cout << "livgo from PCL:\n";
  print("point-to-plane ICP", to_icp);
  print("GICP", to_gicp);

  // The tolerance, against each independent solution.
  EXPECT_LT(to_icp.translation_m, 0.03);
  EXPECT_LT(to_gicp.translation_m, 0.03);
  EXPECT_LT(to_icp.rotation_deg.norm(), 0.1);
  EXPECT_LT(to_gicp.rotation_deg.norm(), 0.1);
}

}  // namespace
}  // namespace livgo
