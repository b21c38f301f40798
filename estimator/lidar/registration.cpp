#include "estimator/lidar/registration.hpp"

#include <algorithm>
#include <cmath>

#include "estimator/esikf/iterated_update.hpp"
#include "estimator/lidar/degeneracy.hpp"
#include "estimator/lidar/preprocess.hpp"

namespace livgo::lidar {

void RegistrationOptions::bind(ConfigSection& s) {
  s.field("downsample_voxel_m", downsample_voxel_m, "source downsample voxel, m");
  s.field("max_rounds", max_rounds, "updates, each re-associating");
  s.field("initial_position_sigma_m", initial_position_sigma_m, "prior of the first round");
  s.field("initial_rotation_sigma_rad", initial_rotation_sigma_rad, "prior of the first round");
  s.field("final_position_sigma_m", final_position_sigma_m, "prior of the last rounds");
  s.field("final_rotation_sigma_rad", final_rotation_sigma_rad, "prior of the last rounds");
  s.field("converged_position_m", converged_position_m, "round step below which it stops");
  s.field("converged_rotation_rad", converged_rotation_rad, "round step below which it stops");
}

namespace {

std::vector<Eigen::Vector3d> downsample(const std::vector<Eigen::Vector3d>& points, double voxel) {
  std::vector<ScanPoint> scan;
  scan.reserve(points.size());
  for (const auto& p : points) {
    if (p.allFinite()) scan.push_back(ScanPoint{p, 0.0, 0.f});
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : voxel_downsample(scan, voxel)) out.push_back(p.position);
  return out;
}

}  // namespace

RegistrationResult register_scan(const std::vector<Eigen::Vector3d>& source,
                                 const std::vector<Eigen::Vector3d>& target,
                                 const Eigen::Isometry3d& initial_target_T_source,
                                 const RegistrationOptions& options,
                                 const VoxelMapOptions& map_options,
                                 const PointToPlaneOptions& point_options) {
  // Without an IMU there is nothing better to follow in a weak direction than the data: the
  // odometry's weak-direction rule (PointToPlaneOptions::min_information) does not apply.
  PointToPlaneOptions noise = point_options;
  noise.min_information = 0.0;
  RegistrationResult result;
  VoxelMap map(map_options);
  {
    std::vector<MapPoint> target_points;
    target_points.reserve(target.size());
    for (const auto& p : target) {
      if (!p.allFinite()) continue;
      target_points.push_back(MapPoint{
          p, lidar_point_covariance(p, noise.range_sigma_m, noise.bearing_sigma_rad)});
    }
    map.insert(target_points);
  }
  result.target_planes = map.plane_count();

  const std::vector<Eigen::Vector3d> points = downsample(source, options.downsample_voxel_m);
  result.source_points = points.size();
  const std::vector<Eigen::Matrix3d> covariances =
      imu_frame_covariances(points, Eigen::Matrix3d::Identity(), noise);

  esikf::State x;
  x.R = initial_target_T_source.linear();
  x.p = initial_target_T_source.translation();
  esikf::IteratedUpdateOptions update;
  update.max_iterations = 3;
  const int rounds = std::max(1, options.max_rounds);
  esikf::Covariance information = esikf::Covariance::Zero();
  for (int round = 0; round < rounds; ++round) {
    // Geometric shrink of the prior from its initial to its final sigma over the first half.
    const double w = std::min(1.0, round / std::max(1.0, 0.5 * rounds));
    const double pos_sigma = options.initial_position_sigma_m *
                             std::pow(options.final_position_sigma_m /
                                          options.initial_position_sigma_m, w);
    const double rot_sigma = options.initial_rotation_sigma_rad *
                             std::pow(options.final_rotation_sigma_rad /
                                          options.initial_rotation_sigma_rad, w);
    esikf::Covariance P = esikf::Covariance::Identity();
    P.block<3, 3>(esikf::idx::rot, esikf::idx::rot) *= rot_sigma * rot_sigma;
    P.block<3, 3>(esikf::idx::pos, esikf::idx::pos) *= pos_sigma * pos_sigma;
    PointToPlaneModel model(map, points, covariances, P, noise);
    const esikf::State before = x;
    const esikf::UpdateResult u = esikf::iterated_update(x, P, model, update);
    result.rounds = round + 1;
    if (!u.applied) break;
    information = u.information;
    const esikf::ErrorVector step = esikf::boxminus(x, before);
    if (w >= 1.0 && step.segment<3>(esikf::idx::pos).norm() < options.converged_position_m &&
        step.segment<3>(esikf::idx::rot).norm() < options.converged_rotation_rad) {
      result.converged = true;
      break;
    }
  }
  result.target_T_source.linear() = x.R;
  result.target_T_source.translation() = x.p;

  // Residual statistics at the final estimate, with a fresh association and the final gate.
  esikf::Covariance P = esikf::Covariance::Identity() * 1e-12;
  PointToPlaneModel model(map, points, covariances, P, noise);
  esikf::Linearization lin;
  if (model.linearize(x, true, lin)) {
    result.matched = static_cast<size_t>(lin.rows());
    std::vector<double> abs_r(lin.rows());
    double sum2 = 0.0;
    for (int i = 0; i < lin.rows(); ++i) {
      abs_r[i] = std::abs(lin.residual[i]);
      sum2 += lin.residual[i] * lin.residual[i];
    }
    result.rms_m = std::sqrt(sum2 / lin.rows());
    std::nth_element(abs_r.begin(), abs_r.begin() + abs_r.size() / 2, abs_r.end());
    result.median_abs_m = abs_r[abs_r.size() / 2];
  }
  const DegeneracyMeasure d = pose_information_eigenvalues(information);
  result.lambda_min_position = d.lambda_min_position;
  result.lambda_min_rotation = d.lambda_min_rotation;
  return result;
}

}  // namespace livgo::lidar
