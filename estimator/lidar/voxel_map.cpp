#include "estimator/lidar/voxel_map.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace livgo::lidar {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// ConfigSection reads lists as doubles; a fractional point count is a typo, not a rounding case.
std::vector<int> to_counts(const std::vector<double>& values) {
  std::vector<int> out;
  out.reserve(values.size());
  for (const double v : values) {
    if (!(std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e9)) {
      throw Error("voxel_map.layer_min_points: expected whole numbers, got " + std::to_string(v));
    }
    out.push_back(static_cast<int>(v));
  }
  return out;
}

void require(bool ok, const char* what) {
  if (!ok) throw Error(std::string("voxel_map: ") + what);
}

void validate(const VoxelMapOptions& o) {
  require(std::isfinite(o.voxel_size) && o.voxel_size > 0.0, "voxel_size must be > 0");
  // 2^20 subdivisions is far below any useful leaf size; deeper means a typo.
  require(o.max_layer >= 0 && o.max_layer <= 20, "max_layer must be in [0, 20]");
  require(!o.layer_min_points.empty(), "layer_min_points must not be empty");
  for (const int n : o.layer_min_points) require(n >= 1, "layer_min_points must be >= 1");
  require(o.planar_threshold >= 0.0, "planar_threshold must be >= 0");
  require(o.planar_threshold_layer_scale > 0.0 && o.planar_threshold_layer_scale <= 1.0,
          "planar_threshold_layer_scale must be in (0, 1]");
  require(o.min_spread_ratio >= 0.0 && o.min_spread_ratio <= 1.0,
          "min_spread_ratio must be in [0, 1]");
  require(o.refit_every >= 1, "refit_every must be >= 1");
  require(o.max_points_per_voxel >= 1, "max_points_per_voxel must be >= 1");
  require(!(o.map_radius_m <= 0.0) && !std::isnan(o.map_radius_m), "map_radius_m must be > 0");
  require(std::isfinite(o.sigma_gate) && o.sigma_gate > 0.0, "sigma_gate must be > 0");
  require(!std::isnan(o.laid_position_sigma_max_m),
          "laid_position_sigma_max_m must be a number (negative: no cap)");
}

bool finite_point(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov) {
  return p.allFinite() && cov.allFinite();
}

// Keys must fit in long long; far beyond that a cast would be undefined behaviour.
std::optional<VoxelKey> key_of(const Eigen::Vector3d& p, double voxel_size) {
  constexpr double limit = 4e18;
  const Eigen::Vector3d scaled = p / voxel_size;
  if (!scaled.allFinite() || scaled.cwiseAbs().maxCoeff() >= limit) return std::nullopt;
  return VoxelKey{static_cast<long long>(std::floor(scaled.x())),
                  static_cast<long long>(std::floor(scaled.y())),
                  static_cast<long long>(std::floor(scaled.z()))};
}

Eigen::Vector3d center_of(const VoxelKey& k, double voxel_size) {
  return (Eigen::Vector3d(static_cast<double>(k.x), static_cast<double>(k.y),
                          static_cast<double>(k.z)) +
          Eigen::Vector3d::Constant(0.5)) *
         voxel_size;
}

// The best plane seen so far while searching several voxels.
struct Candidate {
  PlaneMatch match;
  double likelihood = -1.0;
};

void consider(const PlaneFit& plane, int layer, const Eigen::Vector3d& p,
              const Eigen::Matrix3d& cov, double sigma_gate, double extent_sigma,
              Candidate& best) {
  const Eigen::Vector3d diff = p - plane.center;
  const double distance = plane.normal.dot(diff);
  // The plane is only known where its points were: reject projections beyond 3 sigma of the
  // points' in-plane spread (an ellipse; FAST-LIVO2's circle of 3 sqrt(l2) is the round case).
  const double a1 = plane.axes.col(1).dot(diff);
  const double a2 = plane.axes.col(2).dot(diff);
  // l2 >= l1 > l0 >= 0 for every valid fit, so both divisions are safe.
  const double spread = a1 * a1 / plane.eigenvalues(1) + a2 * a2 / plane.eigenvalues(2);
  if (!(spread <= extent_sigma * extent_sigma)) return;

  Eigen::Matrix<double, 1, 6> J;
  J << diff.transpose(), -plane.normal.transpose();
  const double variance =
      (J * plane.covariance * J.transpose())(0, 0) + plane.normal.dot(cov * plane.normal);
  if (!(variance > 0.0) || !std::isfinite(variance)) return;
  const double sigma = std::sqrt(variance);
  if (!(std::fabs(distance) < sigma_gate * sigma)) return;

  const double likelihood = std::exp(-0.5 * distance * distance / variance) / sigma;
  if (likelihood <= best.likelihood) return;
  best.likelihood = likelihood;
  best.match.distance = distance;
  best.match.variance = variance;
  best.match.layer = layer;
  best.match.plane = &plane;
}

}  // namespace

void VoxelMapOptions::bind(ConfigSection& s) {
  s.field("voxel_size", voxel_size, "root voxel edge, m");
  s.field("max_layer", max_layer, "octree levels below the root (0: root only)");
  std::vector<double> min_points(layer_min_points.begin(), layer_min_points.end());
  s.field("layer_min_points", min_points,
          "points a voxel needs to fit a plane, per layer from the root; last entry reused");
  if (s.reading()) layer_min_points = to_counts(min_points);
  s.field("planar_threshold", planar_threshold,
          "a root voxel is a plane when its smallest scatter eigenvalue is below this, m^2");
  s.field("planar_threshold_layer_scale", planar_threshold_layer_scale,
          "each octree layer's planar threshold is its parent's times this (1: the same at all)");
  s.field("min_spread_ratio", min_spread_ratio,
          "a plane needs middle/largest eigenvalue at least this (rejects single scan rings)");
  s.field("refit_every", refit_every, "refit a plane after this many new points");
  s.field("max_points_per_voxel", max_points_per_voxel,
          "after this many points a voxel's plane is frozen and new points are dropped");
  s.field("map_radius_m", map_radius_m, "root voxels farther than this are dropped, m");
  s.field("sigma_gate", sigma_gate, "match gate on |distance| in sigmas of its variance");
  s.field("extent_sigma", extent_sigma,
          "a match must project within this many sigmas of the plane's in-plane spread");
  s.field("neighbours_always", neighbours_always,
          "search face-neighbour voxels even when the own voxel has a plane");
  s.field("laid_position_sigma_max_m", laid_position_sigma_max_m,
          "cap on the pose position sigma a laid point inherits, m (negative: no cap)");
}

PlaneFit fit_plane(const std::vector<MapPoint>& points) {
  PlaneFit fit;
  const std::size_t count = points.size();
  if (count < 3) return fit;
  const double n = static_cast<double>(count);

  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const MapPoint& p : points) sum += p.position;
  fit.center = sum / n;
  // Two passes: centring first keeps the scatter accurate far from the origin.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const MapPoint& p : points) {
    const Eigen::Vector3d d = p.position - fit.center;
    scatter += d * d.transpose();
  }
  scatter /= n;

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (solver.info() != Eigen::Success) return fit;
  const Eigen::Vector3d l = solver.eigenvalues();  // ascending
  const Eigen::Matrix3d U = solver.eigenvectors();
  fit.eigenvalues = l;
  fit.axes = U;
  fit.normal = U.col(0);
  if (!(l(1) - l(0) > 1e-12 * l(2))) return fit;

  // du0 = sum_{m=1,2} u_m u_m^T dA u0 / (l0 - l_m), with dA/dp_i = ((p_i - q) dp_i^T + dp_i
  // (p_i - q)^T) / N (the mean's own shift cancels because sum (p_j - q) = 0), so row m of F is
  // (p_i - q)^T (u_m u0^T + u0 u_m^T) / (N (l0 - l_m)) and d normal = U F dp_i.
  const Eigen::Vector3d u0 = U.col(0);
  const Eigen::Matrix3d center_jacobian = Eigen::Matrix3d::Identity() / n;
  Matrix6d covariance = Matrix6d::Zero();
  for (const MapPoint& p : points) {
    const Eigen::Vector3d d = p.position - fit.center;
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    for (int m = 1; m < 3; ++m) {
      const Eigen::Vector3d um = U.col(m);
      F.row(m) = ((um * u0.dot(d) + u0 * um.dot(d)) / (n * (l(0) - l(m)))).transpose();
    }
    Eigen::Matrix<double, 6, 3> J;
    J.topRows<3>() = U * F;
    J.bottomRows<3>() = center_jacobian;
    covariance += J * p.covariance * J.transpose();
  }
  fit.covariance = covariance;
  fit.valid = fit.covariance.allFinite() && fit.normal.allFinite();
  return fit;
}

Eigen::Matrix3d lidar_point_covariance(const Eigen::Vector3d& p, double range_sigma_m,
                                       double bearing_sigma_rad) {
  const double range = p.norm();
  const double range_var = range_sigma_m * range_sigma_m;
  if (!(range > 0.0)) return range_var * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d d = p / range;
  const Eigen::Matrix3d along = d * d.transpose();
  // FAST-LIVO2 builds the cross-ray basis explicitly (and uses sin(bearing)); the projector
  // I - d d^T is the same for small angles and has no singular direction.
  const double across_sigma = range * bearing_sigma_rad;
  return range_var * along + across_sigma * across_sigma * (Eigen::Matrix3d::Identity() - along);
}

Eigen::Matrix3d cap_covariance(const Eigen::Matrix3d& covariance, double sigma_max) {
  if (sigma_max < 0.0) return covariance;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  const Eigen::Vector3d variances = eig.eigenvalues().cwiseMax(0.0).cwiseMin(sigma_max * sigma_max);
  return eig.eigenvectors() * variances.asDiagonal() * eig.eigenvectors().transpose();
}

// One octree voxel. A leaf holds points (until frozen) and possibly a plane; a split voxel
// holds only its children.
struct VoxelMap::Node {
  Eigen::Vector3d center;
  double half_size;
  int layer;
  std::vector<MapPoint> points;
  int new_points = 0;   // since the last fit
  bool fitted = false;  // first fit done (later fits follow refit_every)
  bool frozen = false;  // reached max_points_per_voxel: plane fixed, points dropped
  // Both inline: every association walks root -> children -> plane, and each pointer to
  // follow there was a cache miss of its own.
  std::optional<PlaneFit> plane;  // set while the last fit was planar
  bool has_children = false;
  std::array<std::unique_ptr<Node>, 8> children;

  Node(const Eigen::Vector3d& c, double half, int l) : center(c), half_size(half), layer(l) {}

  // Points outside the cube (neighbour-voxel queries) go to the nearest child.
  int child_index(const Eigen::Vector3d& p) const {
    return (p.x() >= center.x() ? 1 : 0) | (p.y() >= center.y() ? 2 : 0) |
           (p.z() >= center.z() ? 4 : 0);
  }

  Node& child_for(const Eigen::Vector3d& p) {
    const int i = child_index(p);
    std::unique_ptr<Node>& child = children[static_cast<std::size_t>(i)];
    if (!child) {
      const double q = 0.5 * half_size;
      const Eigen::Vector3d offset((i & 1) ? q : -q, (i & 2) ? q : -q, (i & 4) ? q : -q);
      child = std::make_unique<Node>(center + offset, q, layer + 1);
    }
    return *child;
  }

  std::size_t min_points(const VoxelMapOptions& o) const {
    const std::size_t last = o.layer_min_points.size() - 1;
    return static_cast<std::size_t>(
        o.layer_min_points[std::min(static_cast<std::size_t>(layer), last)]);
  }

  void add(const MapPoint& point, const VoxelMapOptions& o) {
    if (has_children) {
      child_for(point.position).add(point, o);
      return;
    }
    if (frozen) return;
    points.push_back(point);
    ++new_points;
    const bool full = points.size() >= static_cast<std::size_t>(o.max_points_per_voxel);
    const bool first_fit = !fitted && points.size() >= min_points(o);
    const bool refit = fitted && new_points >= o.refit_every;
    if (!(full || first_fit || refit)) return;
    fit(o);
    if (full && !has_children) freeze();
  }

  void fit(const VoxelMapOptions& o) {
    fitted = true;
    new_points = 0;
    PlaneFit f = fit_plane(points);
    const bool thin =
        f.valid && f.eigenvalues(0) < o.planar_threshold *
                                          std::pow(o.planar_threshold_layer_scale, layer);
    if (thin && f.eigenvalues(1) >= o.min_spread_ratio * f.eigenvalues(2)) {
      plane = std::move(f);
      return;
    }
    plane.reset();
    // Splitting helps only a thick (non-planar) voxel. A degenerate fit (line, repeated
    // point) or a thin line of points (one scan ring) waits for more points instead.
    if (f.valid && !thin && layer < o.max_layer) split(o);
  }

  void split(const VoxelMapOptions& o) {
    has_children = true;
    std::vector<MapPoint> moved;
    moved.swap(points);
    for (const MapPoint& p : moved) child_for(p.position).add(p, o);
  }

  void freeze() {
    frozen = true;
    std::vector<MapPoint>().swap(points);  // release the memory, not just the size
  }

  void search(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, const VoxelMapOptions& o,
              Candidate& best) const {
    if (plane) {
      consider(*plane, layer, p, cov, o.sigma_gate, o.extent_sigma, best);
      return;
    }
    if (!has_children) return;
    const std::unique_ptr<Node>& child = children[static_cast<std::size_t>(child_index(p))];
    if (child) child->search(p, cov, o, best);
  }

  void count(std::size_t& planes, std::size_t& stored) const {
    if (plane) ++planes;
    stored += points.size();
    if (!has_children) return;
    for (const std::unique_ptr<Node>& child : children) {
      if (child) child->count(planes, stored);
    }
  }
};

VoxelMap::VoxelMap(VoxelMapOptions options) : options_(std::move(options)) { validate(options_); }
VoxelMap::~VoxelMap() = default;
VoxelMap::VoxelMap(VoxelMap&&) = default;
VoxelMap& VoxelMap::operator=(VoxelMap&&) = default;

void VoxelMap::insert(const std::vector<MapPoint>& points) {
  const double size = options_.voxel_size;
  for (const MapPoint& point : points) {
    if (!finite_point(point.position, point.covariance)) continue;
    const std::optional<VoxelKey> key = key_of(point.position, size);
    if (!key) continue;
    std::unique_ptr<Node>& root = roots_.at(*key);
    if (!root) root = std::make_unique<Node>(center_of(*key, size), 0.5 * size, 0);
    root->add(point, options_);
  }
}

std::optional<PlaneMatch> VoxelMap::match(const Eigen::Vector3d& position,
                                          const Eigen::Matrix3d& covariance) const {
  if (!finite_point(position, covariance)) return std::nullopt;
  const double size = options_.voxel_size;
  const std::optional<VoxelKey> key = key_of(position, size);
  if (!key) return std::nullopt;

  Candidate best;
  const auto search_root = [&](const VoxelKey& k) {
    if (const Node* root = roots_.find(k)) root->search(position, covariance, options_, best);
  };
  search_root(*key);
  if (best.likelihood >= 0.0 && !options_.neighbours_always) return best.match;

  // A point near a face may belong to the plane of the next voxel (the plane's points ended at
  // the boundary but the surface goes on).
  const Eigen::Vector3d offset = position - center_of(*key, size);
  const double quarter = 0.25 * size;
  for (int axis = 0; axis < 3; ++axis) {
    int step = 0;
    if (offset(axis) > quarter) step = 1;
    if (offset(axis) < -quarter) step = -1;
    if (step == 0) continue;
    VoxelKey near = *key;
    (axis == 0 ? near.x : axis == 1 ? near.y : near.z) += step;
    search_root(near);
  }
  if (best.likelihood < 0.0) return std::nullopt;
  return best.match;
}

std::size_t VoxelMap::remove_far_from(const Eigen::Vector3d& position) {
  if (!position.allFinite()) return 0;
  const double radius = options_.map_radius_m;
  return roots_.erase_if([&](const VoxelKey& key, const Node&) {
    return (center_of(key, options_.voxel_size) - position).norm() > radius;
  });
}

std::size_t VoxelMap::root_voxel_count() const { return roots_.size(); }

std::size_t VoxelMap::plane_count() const {
  std::size_t planes = 0;
  std::size_t stored = 0;
  roots_.for_each([&](const VoxelKey&, const Node& root) { root.count(planes, stored); });
  return planes;
}

std::size_t VoxelMap::point_count() const {
  std::size_t planes = 0;
  std::size_t stored = 0;
  roots_.for_each([&](const VoxelKey&, const Node& root) { root.count(planes, stored); });
  return stored;
}

const VoxelMapOptions& VoxelMap::options() const { return options_; }

}  // namespace livgo::lidar
