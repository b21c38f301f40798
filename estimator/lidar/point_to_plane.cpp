#include "estimator/lidar/point_to_plane.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <unordered_map>

#include "core/error.hpp"
#include "core/lie.hpp"

namespace livgo::lidar {

using esikf::idx::map_offset;
using esikf::idx::pos;
using esikf::idx::rot;

void PointToPlaneOptions::bind(ConfigSection& s) {
  s.field("range_sigma_m", range_sigma_m, "LiDAR range noise, m");
  s.field("bearing_sigma_rad", bearing_sigma_rad, "LiDAR bearing noise, rad");
  s.field("min_variance_m2", min_variance_m2, "floor of a point-to-plane residual variance");
  s.field("min_information", min_information,
          "pose directions with less scan information than this (m^-2) follow the IMU, 0: off");
  s.field("weak_floor_hysteresis", weak_floor_hysteresis,
          "once the smoothed position information, after reaching this many times "
          "min_information, falls below min_information, the floor is this many times higher "
          "until the information reaches it again (1: off)");
  s.field("plane_noise_factor", plane_noise_factor,
          "position directions with less information than this times the planes' normal "
          "noise alone gives follow the IMU, 0: off");
  s.field("freeze_weak_motion", freeze_weak_motion,
          EnumNames<esikf::WeakMotionFreeze>{
              {"off", esikf::WeakMotionFreeze::off},
              {"position_velocity", esikf::WeakMotionFreeze::position_velocity},
              {"with_accel_bias", esikf::WeakMotionFreeze::with_accel_bias}},
          "along a dropped position direction the update does not correct position and "
          "velocity (position_velocity), nor the accelerometer bias along it (with_accel_bias)");
  s.field("hold_accel_bias_until_turn_deg", hold_accel_bias_until_turn_deg,
          "the update leaves the horizontal accelerometer bias alone until the rig has "
          "turned by this much about gravity, deg (0: off)");
  s.field("rotation_scale_m", rotation_scale_m,
          "rotation information is counted at this lever, m (rad -> m)");
  s.field("shared_plane_errors", shared_plane_errors,
          "a plane's fit error is one error shared by all points matched to it (false: "
          "independent per point)");
  s.field("threads", threads, "threads for the plane association");
}

std::vector<Eigen::Matrix3d> imu_frame_covariances(const std::vector<Eigen::Vector3d>& lidar_points,
                                                   const Eigen::Matrix3d& imu_R_lidar,
                                                   const PointToPlaneOptions& options) {
  std::vector<Eigen::Matrix3d> out;
  out.reserve(lidar_points.size());
  for (const auto& p : lidar_points) {
    const Eigen::Matrix3d c =
        lidar_point_covariance(p, options.range_sigma_m, options.bearing_sigma_rad);
    out.push_back(imu_R_lidar * c * imu_R_lidar.transpose());
  }
  return out;
}

void validate(const PointToPlaneOptions& o) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("lidar_update: ") + what);
  };
  require(!std::isnan(o.min_information), "min_information must be a number");
  require(std::isfinite(o.hold_accel_bias_until_turn_deg) && o.hold_accel_bias_until_turn_deg <= 180.0,
          "hold_accel_bias_until_turn_deg must be at most 180 (0: off)");
  // std::max(1.0, NaN) is 1: a NaN factor would switch the hysteresis off without a word.
  require(std::isfinite(o.weak_floor_hysteresis),
          "weak_floor_hysteresis must be a finite number (1 or less: off)");
}

AccelBiasHold next_accel_bias_hold(const PointToPlaneOptions& options, AccelBiasHold hold,
                                   const Eigen::Matrix3d& G_R_I, const Eigen::Vector3d& gravity) {
  if (options.hold_accel_bias_until_turn_deg <= 0.0 || hold.turned) return hold;
  const Eigen::Vector3d up = -gravity.normalized();
  const auto horizontal = [&](int axis) {
    const Eigen::Vector3d a = G_R_I.col(axis);
    return Eigen::Vector3d(a - up * up.dot(a));
  };
  if (!hold.has_reference) {
    int best = 0;
    for (int a = 1; a < 3; ++a) {
      if (horizontal(a).norm() > horizontal(best).norm()) best = a;
    }
    hold.has_reference = true;
    hold.axis = best;
    hold.heading = horizontal(best).normalized();
    return hold;
  }
  const Eigen::Vector3d now = horizontal(hold.axis);
  if (now.norm() < 1e-3) return hold;  // the axis points up: no heading to read
  const double cos_turn = std::clamp(now.normalized().dot(hold.heading), -1.0, 1.0);
  if (std::acos(cos_turn) * 180.0 / M_PI >= options.hold_accel_bias_until_turn_deg) {
    hold.turned = true;
  }
  return hold;
}

WeakFloorState next_weak_floor_state(const PointToPlaneOptions& options, WeakFloorState state,
                                     double smoothed_position_information) {
  const double factor = std::max(1.0, options.weak_floor_hysteresis);
  if (factor <= 1.0) return {};
  if (smoothed_position_information >= factor * options.min_information) return {true, false};
  if (state.armed && smoothed_position_information < options.min_information) state.raised = true;
  return state;
}

double weak_direction_floor(const PointToPlaneOptions& options, const WeakFloorState& state) {
  return state.raised ? std::max(1.0, options.weak_floor_hysteresis) * options.min_information
                      : options.min_information;
}

void add_plane_noise_information(const Eigen::Matrix3d& normal_covariance, double variance,
                                 bool with_map_offset, Eigen::MatrixXd& information) {
  // The row's position Jacobian is n^T; with the normal off by dn it claims dn of information
  // along the plane that it does not have, E[dn dn^T] / variance. (Its rotation Jacobian is
  // off by as much, but a normal error only tilts the rotation by its own size: plain noise.)
  // A normal known to worse than about a radian is a random direction: its unit of
  // information lands anywhere (the first-order covariance of a plane whose two smallest
  // spreads are alike is far larger than that), so the covariance is capped at trace 1.
  const double trace = normal_covariance.trace();
  const Eigen::Matrix3d c = (trace > 1.0 ? 1.0 / trace : 1.0) * normal_covariance / variance;
  information.block<3, 3>(3, 3) += c;
  if (with_map_offset) {
    information.block<3, 3>(6, 6) += c;
    information.block<3, 3>(3, 6) -= c;
    information.block<3, 3>(6, 3) -= c;
  }
}

PointToPlaneModel::PointToPlaneModel(const VoxelMap& map,
                                     const std::vector<Eigen::Vector3d>& points_imu,
                                     const std::vector<Eigen::Matrix3d>& cov_imu,
                                     const esikf::Covariance& prior,
                                     const PointToPlaneOptions& options, bool estimate_map_offset)
    : map_(map),
      points_(points_imu),
      covariances_(cov_imu),
      prior_rot_cov_(prior.block<3, 3>(rot, rot)),
      prior_pos_cov_(esikf::map_relative_position_covariance(prior, estimate_map_offset)),
      options_(options),
      estimate_map_offset_(estimate_map_offset) {}

void PointToPlaneModel::associate(const esikf::State& x) {
  // Each point is matched independently against the (read-only) map: contiguous chunks of
  // points go to threads, each appending to its own list; the lists are joined in chunk order,
  // so the result is the same for any thread count.
  const size_t n = points_.size();
  const size_t threads = std::clamp<size_t>(static_cast<size_t>(std::max(1, options_.threads)),
                                            1, std::max<size_t>(1, n / 500));
  const size_t chunk = (n + threads - 1) / threads;
  std::vector<std::vector<Match>> found(threads);
  auto work = [&](size_t t) {
    const size_t begin = std::min(n, t * chunk), end = std::min(n, (t + 1) * chunk);
    std::vector<Match>& out = found[t];
    out.reserve(end - begin);
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d& p = points_[i];
      const Eigen::Vector3d world = x.R * p + x.p - x.map_offset;
      // The gate sees the point's uncertainty in the map, pose uncertainty included.
      const Eigen::Matrix3d Rp_hat = x.R * hat(p);
      const Eigen::Matrix3d cov = x.R * covariances_[i] * x.R.transpose() +
                                  Rp_hat * prior_rot_cov_ * Rp_hat.transpose() + prior_pos_cov_;
      if (const auto plane = map_.match(world, cov)) {
        out.push_back(Match{i, plane->plane});
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  matches_.clear();
  for (auto& part : found) matches_.insert(matches_.end(), part.begin(), part.end());
}

bool PointToPlaneModel::linearize(const esikf::State& x, bool reassociate,
                                  esikf::Linearization& out) {
  if (reassociate || matches_.empty()) associate(x);
  const int m = static_cast<int>(matches_.size());
  if (m == 0) return false;
  const int cols = estimate_map_offset_ ? 9 : 6;
  out.columns = {rot, rot + 1, rot + 2, pos, pos + 1, pos + 2};
  out.min_information = options_.min_information;
  // With the map offset estimated a weak direction is one of p - m (the update freezes p, v
  // and m along it). The caller turns the freeze and the hold off where the GNSS resolves
  // those states (after the georeference).
  out.freeze_weak_motion = options_.freeze_weak_motion;
  out.held_accel_bias.resize(3, 0);
  if (hold_accel_bias_) {
    out.held_accel_bias = x.R.transpose() * esikf::s2_basis(x.gravity);
  }
  out.column_scale.resize(cols);
  out.column_scale.head<3>().setConstant(options_.rotation_scale_m);
  out.column_scale.tail(cols - 3).setConstant(1.0);
  if (estimate_map_offset_) {
    out.columns.insert(out.columns.end(), {map_offset, map_offset + 1, map_offset + 2});
    // The rows see p - m only: the unit direction (0, a, -a)/sqrt(2) is a relative step of
    // sqrt(2) a and so carries twice the information of a. Scaling p's and m's columns by
    // sqrt(2) makes the weak-direction test the same as on (dtheta, dp - dm) alone.
    out.column_scale.tail<6>().setConstant(std::sqrt(2.0));
  }
  out.residual.resize(m);
  out.jacobian.resize(m, cols);
  out.variance.resize(m);
  const bool noise = options_.plane_noise_factor > 0.0;
  out.noise_information_factor = options_.plane_noise_factor;
  if (noise) out.noise_information = Eigen::MatrixXd::Zero(cols, cols);
  const bool shared = options_.shared_plane_errors;
  out.shared_group.clear();
  out.shared_covariance.clear();
  std::unordered_map<const PlaneFit*, int> group_of_plane;
  if (shared) {
    group_of_plane.reserve(static_cast<size_t>(m));
    out.shared_group.resize(m);
    out.shared_sensitivity.resize(m, 6);
  }
  for (int k = 0; k < m; ++k) {
    const Match& match = matches_[k];
    const PlaneFit& plane = *match.plane;
    const Eigen::Vector3d& p = points_[match.point];
    const Eigen::Vector3d world = x.R * p + x.p - x.map_offset;
    const Eigen::Vector3d& n = plane.normal;
    out.residual[k] = -n.dot(world - plane.center);
    out.jacobian.block<1, 3>(k, 0) = -n.transpose() * x.R * hat(p);
    out.jacobian.block<1, 3>(k, 3) = n.transpose();
    if (estimate_map_offset_) out.jacobian.block<1, 3>(k, 6) = -n.transpose();
    Eigen::Matrix<double, 1, 6> J_plane;
    J_plane << (world - plane.center).transpose(), -n.transpose();
    double var = n.dot(x.R * covariances_[match.point] * x.R.transpose() * n);
    if (shared) {
      // The plane's part goes into its group's shared error instead of this row's variance.
      const auto [it, added] =
          group_of_plane.emplace(&plane, static_cast<int>(out.shared_covariance.size()));
      if (added) out.shared_covariance.push_back(plane.covariance);
      out.shared_group[k] = it->second;
      out.shared_sensitivity.row(k) = J_plane;
    } else {
      var += (J_plane * plane.covariance * J_plane.transpose())(0, 0);
    }
    out.variance[k] = std::max(var, options_.min_variance_m2);
    if (noise) add_plane_noise_information(plane.covariance.topLeftCorner<3, 3>(),
                                           out.variance[k], estimate_map_offset_,
                                           out.noise_information);
  }
  return true;
}

}  // namespace livgo::lidar
