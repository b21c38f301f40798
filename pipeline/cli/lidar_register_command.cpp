// `livgo lidar register --source S --target T [--init M]`: registers one scan against another
// with the estimator's VoxelMap point-to-plane update and prints target_T_source.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"
#include "core/error.hpp"
#include "estimator/lidar/registration.hpp"
#include "pipeline/point_cloud_io.hpp"

namespace livgo::cli {

namespace {

struct RegisterArgs {
  ConfigArgs config;
  std::string source, target, init;
  bool json = false;
};

// 16 numbers, row-major: from a file or given inline ("1 0 0 0.5 0 1 ...").
Eigen::Isometry3d parse_init(const std::string& text) {
  std::stringstream in;
  std::ifstream file(text);
  std::string where = "--init";
  if (file) {
    in << file.rdbuf();
    where = text;
  } else {
    in << text;
  }
  std::string all = in.str();
  for (char& c : all) {
    if (c == ',' || c == '[' || c == ']' || c == ';') c = ' ';
  }
  std::istringstream values(all);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(values >> m(i / 4, i % 4))) {
      throw InputError(where, "expected a 4x4 matrix: 16 numbers, row-major");
    }
  }
  const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
  if (!m.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      std::abs(R.determinant() - 1.0) > 1e-3 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw InputError(where, "not a rigid transform (rotation block not orthonormal or last row not 0 0 0 1)");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = m.block<3, 1>(0, 3);
  return T;
}

struct RegistrationConfig {
  lidar::RegistrationOptions registration;
  lidar::VoxelMapOptions voxel_map;
  lidar::PointToPlaneOptions noise;
};

RegistrationConfig load_registration_config(const ConfigArgs& args) {
  // The same file as `livgo map` (voxel_map, lidar_update) plus a `registration` section.
  Config config = args.config_file.empty() ? Config() : Config::load_file(args.config_file);
  for (const auto& assignment : args.overrides) config.apply_override(assignment);
  RegistrationConfig out;
  ProgramOptions all;
  all.for_each_section([&](const char* name, auto& section) { config.read(name, section); });
  config.read("registration", out.registration);
  config.check_all_sections_read();
  out.voxel_map = all.map.estimator.voxel_map;
  out.noise = all.map.estimator.lidar_update;
  return out;
}

}  // namespace

void register_lidar_command(CLI::App& app) {
  auto* group = app.add_subcommand("lidar", "LiDAR tools");
  group->require_subcommand(1);
  auto args = std::make_shared<RegisterArgs>();
  auto* cmd = group->add_subcommand(
      "register", "Register a source scan to a target scan (PLY or PCD) by point-to-plane");
  args->config.add_to(*cmd);
  cmd->add_option("--source", args->source, "scan to move (.ply or .pcd)")->required();
  cmd->add_option("--target", args->target, "scan to register against (.ply or .pcd)")
      ->required();
  cmd->add_option("--init", args->init,
                  "initial target_T_source: a file with 16 numbers or the numbers inline");
  cmd->add_flag("--json", args->json, "print the result as JSON");
  cmd->callback([args] {
    const RegistrationConfig config = load_registration_config(args->config);
    const Eigen::Isometry3d init =
        args->init.empty() ? Eigen::Isometry3d::Identity() : parse_init(args->init);
    const auto source = pipeline::read_point_cloud(args->source);
    const auto target = pipeline::read_point_cloud(args->target);
    const lidar::RegistrationResult r = lidar::register_scan(
        source, target, init, config.registration, config.voxel_map, config.noise);
    if (r.matched == 0) {
      throw Error("lidar register: no source point matched a target plane (are the scans of the "
                  "same place, and is --init close enough?)");
    }
    const Eigen::Matrix4d T = r.target_T_source.matrix();
    if (args->json) {
      nlohmann::json j;
      std::vector<std::vector<double>> rows(4, std::vector<double>(4));
      for (int i = 0; i < 16; ++i) rows[i / 4][i % 4] = T(i / 4, i % 4);
      j["target_T_source"] = rows;
      j["source_points"] = r.source_points;
      j["target_planes"] = r.target_planes;
      j["matched"] = r.matched;
      j["rms_m"] = r.rms_m;
      j["median_abs_m"] = r.median_abs_m;
      j["rounds"] = r.rounds;
      j["converged"] = r.converged;
      j["lambda_min_position"] = r.lambda_min_position;
      j["lambda_min_rotation"] = r.lambda_min_rotation;
      std::cout << j.dump(2) << "\n";
      return;
    }
    for (int i = 0; i < 4; ++i) {
      std::printf("%12.8f %12.8f %12.8f %12.8f\n", T(i, 0), T(i, 1), T(i, 2), T(i, 3));
    }
    std::printf("# matched %zu of %zu source points against %zu target planes; residual rms "
                "%.4f m, median |r| %.4f m; %d rounds%s; lambda_min position %.1f, rotation "
                "%.1f\n",
                r.matched, r.source_points, r.target_planes, r.rms_m, r.median_abs_m, r.rounds,
                r.converged ? ", converged" : ", NOT converged", r.lambda_min_position,
                r.lambda_min_rotation);
  });
}

}  // namespace livgo::cli
