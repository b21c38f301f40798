#pragma once
// Probabilistic adaptive voxel map (Yuan et al. 2022, "Efficient and Probabilistic Adaptive Voxel
// Mapping for Accurate Online LiDAR Odometry"; the VoxelMap of FAST-LIVO2).
//
// Space is cut into root voxels (cubes of side voxel_size) kept in a hash map. Each root is an
// octree: a voxel fits a plane to its points with a covariance propagated from the point
// covariances, and a voxel whose points are not planar splits into 8 children (down to
// max_layer), so that corners and edges end up as several small planes. Scan points are then
// matched to the most likely plane for point-to-plane residuals with a known variance.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "estimator/lidar/voxel_key.hpp"
#include "estimator/lidar/voxel_table.hpp"

namespace livgo::lidar {

struct VoxelMapOptions {
  double voxel_size = 0.5;  // root voxel edge, m
  int max_layer = 2;        // octree levels below the root (0: root only)
  // Points a voxel needs to fit a plane, per layer (root = index 0); the last entry is reused
  // for deeper layers.
  std::vector<int> layer_min_points{5, 5, 5, 5, 5};
  // A root voxel is a plane when the smallest eigenvalue of its point scatter is below this,
  // m^2 (deeper layers: see the next option).
  double planar_threshold = 0.01;
  // Each octree layer's threshold is its parent's times this. An eigenvalue scales with the
  // voxel's edge squared, so 0.25 asks the same thickness relative to the voxel at every layer.
  // 1 is FAST-LIVO2's one threshold for all layers, which every leaf a quarter of a 0.5 m root
  // passes whatever its shape (a smallest eigenvalue is at most edge^2 / 4, 0.004 m^2): a leaf
  // on a corner becomes a 45-degree "plane" with a random tilt along the edge, and in a plain
  // corridor those were most of the LiDAR's information along the axis.
  double planar_threshold_layer_scale = 0.25;
  // A plane also needs a two-dimensional spread: middle over largest eigenvalue at least
  // this. Points of one scan ring (spinning LiDARs) form a line in a voxel; a "plane" through
  // it has an arbitrary tilt, and the next scan's ring at the same sensor angles matches it
  // best when the sensor has not moved, biasing odometry towards standing still.
  double min_spread_ratio = 0.1;
  int refit_every = 5;            // refit a plane after this many new points
  int max_points_per_voxel = 50;  // then the plane is frozen: no refits, new points not stored
  double map_radius_m = 200.0;    // remove_far_from() drops root voxels farther than this
  double sigma_gate = 3.0;        // match accepts |distance| < sigma_gate * sqrt(variance)
  double extent_sigma = 3.0;      // and its projection within this many sigmas of the points
  // Face-neighbour roots are searched always and the most likely plane kept (true), or only
  // when the point's own root has no acceptable plane (false, FAST-LIVO2's rule). The
  // fallback makes associations flip between rounds: `livgo lidar register` on the real scan
  // pair then stops converging (30 rounds, against 19).
  bool neighbours_always = true;
  // A laid point inherits its pose's covariance (FAST-LIVO2), with the position part's sigma
  // capped at this, m (negative: no cap). The pose and the points laid from it share its
  // position error, so a later scan matching them sees only what the error grew since; the
  // whole absolute covariance, metres after a corridor walked on dead reckoning, makes the
  // map laid there worthless when structure returns (campus seed 1 at the corridor's exit,
  // with the handheld preset: lambda_min 100-2000 m^-2 for 5 s against 8000-50000 capped).
  double laid_position_sigma_max_m = -1.0;

  // layer_min_points goes through ConfigSection's list of numbers (there is no std::vector<int>
  // field); values must be whole numbers.
  void bind(ConfigSection& s);
};

// A point in the world frame with its 3x3 position covariance (m^2).
struct MapPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

// Least-squares plane through points with the first-order covariance of [normal; center].
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // eigenvector of the smallest eigenvalue
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   // mean of the points
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // of the scatter, ascending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     // eigenvectors (columns), same order
  // False for fewer than 3 points or when the two smallest eigenvalues coincide (a line or a
  // single point: the normal is undefined and its covariance would divide by zero).
  bool valid = false;
};

// The plane a query point was matched to.
struct PlaneMatch {
  // The plane itself (its normal, centre and [normal; centre] covariance): valid, and the same
  // for every match to it, while the map is not modified.
  const PlaneFit* plane = nullptr;
  double distance = 0.0;  // signed point-to-plane distance normal.dot(p - center)
  // Of `distance`: J cov_plane J^T + n^T cov_point n, J = [p - center, -normal]^T (1x6).
  double variance = 0.0;
  int layer = 0;  // octree layer of the matched leaf
};

// The VoxelMap paper's plane fit: scatter A = 1/N sum (p_i - q)(p_i - q)^T, normal = eigenvector
// of the smallest eigenvalue, covariance sum_i J_i C_i J_i^T by eigenvector perturbation.
PlaneFit fit_plane(const std::vector<MapPoint>& points);

// Covariance of a LiDAR point (sensor frame) from range noise along the ray and bearing noise
// across it (FAST-LIVO2 calcBodyCov): range_sigma^2 d d^T + (r bearing_sigma)^2 (I - d d^T),
// d = p / r. At the sensor origin (no direction) it is range_sigma^2 I.
Eigen::Matrix3d lidar_point_covariance(const Eigen::Vector3d& p, double range_sigma_m,
                                       double bearing_sigma_rad);

// `covariance` with its eigenvalues clamped to [0, sigma_max^2] along its own eigenvectors;
// unchanged for a negative sigma_max (VoxelMapOptions::laid_position_sigma_max_m).
Eigen::Matrix3d cap_covariance(const Eigen::Matrix3d& covariance, double sigma_max);


class VoxelMap {
 public:
  // Throws livgo::Error for options that cannot work (non-positive sizes or counts, ...).
  explicit VoxelMap(VoxelMapOptions options);
  ~VoxelMap();
  VoxelMap(VoxelMap&&);
  VoxelMap& operator=(VoxelMap&&);
  VoxelMap(const VoxelMap&) = delete;
  VoxelMap& operator=(const VoxelMap&) = delete;

  // Adds points (world frame). New root voxels are created; voxels whose point count passes
  // the threshold fit (or refit) their plane; non-planar voxels below max_layer split into 8
  // children and pass their points down. Points with a non-finite position or covariance (or
  // beyond the integer key range) are skipped.
  void insert(const std::vector<MapPoint>& points);

  // Most likely plane for a query point. Searched: the leaf containing p in its own root voxel,
  // and in each face-neighbouring root voxel whose face p is within a quarter voxel of (up to 3
  // neighbours; FAST-LIVO2 looks at one such neighbour and only when the own root fails). A
  // plane qualifies when |distance| < sigma_gate * sqrt(variance) and the projection of p lies
  // within 3 sigma of the plane's points along both in-plane axes (a1^2/l1 + a2^2/l2 <= 9;
  // FAST-LIVO2 accepts the disc of radius 3 sqrt(l2), which is the same for round patches but
  // lets a thin strip of points claim a whole voxel); the highest likelihood
  // exp(-distance^2 / (2 variance)) / sqrt(variance) wins.
  std::optional<PlaneMatch> match(const Eigen::Vector3d& position,
                                  const Eigen::Matrix3d& covariance) const;

  // Sliding map: drops root voxels whose centre is farther than options.map_radius_m from
  // `position`. Returns how many were dropped.
  std::size_t remove_far_from(const Eigen::Vector3d& position);

  std::size_t root_voxel_count() const;
  // The two counts walk every octree (O(voxels)); meant for diagnostics and memory bounds.
  std::size_t plane_count() const;  // leaves that currently hold a plane
  std::size_t point_count() const;  // stored points (frozen voxels keep none)
  const VoxelMapOptions& options() const;

 private:
  struct Node;

  VoxelMapOptions options_;
  VoxelTable<Node> roots_;
};

}  // namespace livgo::lidar
