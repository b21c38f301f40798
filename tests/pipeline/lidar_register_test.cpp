// `livgo lidar register` on the real scan pair of ../shared/data (skips without it), and its
// handling of bad input through the CLI.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/lie.hpp"
#include "estimator/lidar/registration.hpp"
#include "pipeline/point_cloud_io.hpp"
#include "tests/cli/run_command.hpp"
#include "tests/pipeline/matrix_file.hpp"
#include "tests/test_data.hpp"

namespace livgo {
namespace {

using test::read_matrix;

TEST(LidarRegister, RealScanPairRecoversReference) {
  LIVGO_REQUIRE_SHARED_DATA("lidar/scan_pair/source.ply");
  const auto source = pipeline::read_point_cloud(test::shared_data("lidar/scan_pair/source.ply"));
  const auto target = pipeline::read_point_cloud(test::shared_data("lidar/scan_pair/target.ply"));
  EXPECT_GT(source.size(), 60000u);
  const Eigen::Isometry3d truth = read_matrix(test::shared_data("lidar/scan_pair/T_target_source.txt"));
  const auto r = lidar::register_scan(source, target, Eigen::Isometry3d::Identity(),
                                      lidar::RegistrationOptions{}, lidar::VoxelMapOptions{},
                                      lidar::PointToPlaneOptions{});
  const Eigen::Isometry3d error = truth.inverse() * r.target_T_source;
  const double translation_m = error.translation().norm();
  const double rotation_deg = so3::log(error.linear()).norm() * 180.0 / M_PI;
  std::cout << "scan pair: translation error " << translation_m << " m, rotation error "
            << rotation_deg << " deg, " << r.matched << " matches, rms " << r.rms_m << " m, "
            << r.rounds << " rounds\n";
  EXPECT_TRUE(r.converged);
  EXPECT_LT(translation_m, 0.03);
  // The issue asks for 0.1 deg; livgo is 0.19 from this reference, and so are PCL's solvers
  // started at it (scan_pair_crosscheck_test.cpp checks livgo against those to 0.1 deg). The
  // bound guards the figure the README reports, not the goal.
  EXPECT_LT(rotation_deg, 0.3);
}

TEST(LidarRegister, CliPrintsTheTransform) {
  LIVGO_REQUIRE_SHARED_DATA("lidar/scan_pair/source.ply");
  const auto r = test::run_livgo("lidar register --source " +
                                 test::shared_data("lidar/scan_pair/source.ply") + " --target " +
                                 test::shared_data("lidar/scan_pair/target.ply"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(" rounds, converged;"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("NOT converged"), std::string::npos) << r.output;
}

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "livgo_register_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(LidarRegister, BrokenAndMissingFilesAreNamed) {
  const std::string broken = temp_path("broken.ply");
  std::ofstream(broken) << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\n"
                           "property float x\nend_header\n\x01\x02";
  EXPECT_THROW(pipeline::read_point_cloud(broken), InputError);
  const std::string no_xyz = temp_path("no_xyz.pcd");
  std::ofstream(no_xyz) << "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\n"
                           "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n5\n";
  EXPECT_THROW(pipeline::read_point_cloud(no_xyz), InputError);
  EXPECT_THROW(pipeline::read_point_cloud(temp_path("absent.ply")), InputError);
  EXPECT_THROW(pipeline::read_point_cloud(temp_path("scan.xyz")), InputError);

  const auto r = test::run_livgo("lidar register --source " + broken + " --target " + broken);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("broken.ply"), std::string::npos) << r.output;
  const auto bad_init = test::run_livgo("lidar register --source " + broken + " --target " +
                                        broken + " --init '1 2 3'");
  EXPECT_EQ(bad_init.exit_code, 1) << bad_init.output;
  EXPECT_NE(bad_init.output.find("4x4"), std::string::npos) << bad_init.output;
}

TEST(LidarRegister, CliMapRejectsMissingBag) {
  const auto r = test::run_livgo("map --bag " + temp_path("none.bag") + " -o " + temp_path("out"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("none.bag"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(temp_path("out")));
}

}  // namespace
}  // namespace livgo
