#include "sim/lidar_simulator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace livgo::sim {

void LidarSimOptions::bind(ConfigSection& s) {
  s.field("pattern", pattern,
          EnumNames<LidarPattern>{{"livox_avia", LidarPattern::livox_avia},
                                  {"spinning", LidarPattern::spinning}},
          "scan pattern");
  s.field("rate_hz", rate_hz);
  s.field("points_per_scan", points_per_scan, "rosette points per scan");
  s.field("lasers", lasers, "rosette laser count (Livox line ids)");
  s.field("fov_horizontal_deg", fov_horizontal_deg);
  s.field("fov_vertical_deg", fov_vertical_deg);
  s.field("lines", lines, "spinning: number of lines");
  s.field("vertical_min_deg", vertical_min_deg);
  s.field("vertical_max_deg", vertical_max_deg);
  s.field("horizontal_resolution_deg", horizontal_resolution_deg);
  s.field("min_range_m", min_range_m);
  s.field("max_range_m", max_range_m);
  s.field("range_noise_m", range_noise_m);
  s.field("enable_noise", enable_noise);
}

ScanGeometry::Weakest ScanGeometry::weakest() const {
  if (returns <= 0) return {};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(normal_moment);
  return {std::max(0.0, eig.eigenvalues()(0)) / static_cast<double>(returns),
          eig.eigenvectors().col(0)};
}

LidarSimulator::LidarSimulator(const LidarSimOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {}

int LidarSimulator::points_per_scan() const {
  if (options_.pattern == LidarPattern::livox_avia) return options_.points_per_scan;
  const int columns = static_cast<int>(std::lround(360.0 / options_.horizontal_resolution_deg));
  return columns * options_.lines;
}

Eigen::Vector3d LidarSimulator::direction(long long i, int* line) const {
  const double deg = M_PI / 180.0;
  if (options_.pattern == LidarPattern::livox_avia) {
    // Rosette of two counter-rotating prisms, z = (e^{i w1 s} + e^{-i w2 s}) / 2 with
    // incommensurate rates, one phase per laser: coverage grows with integration time, like
    // the Avia's non-repetitive pattern.
    const int laser = static_cast<int>(i % options_.lasers);
    const double point_rate = options_.points_per_scan * options_.rate_hz;
    const double s = static_cast<double>(i) / point_rate;
    const double phase = 2.0 * M_PI * laser / options_.lasers;
    const double w1 = 2.0 * M_PI * 97.31, w2 = 2.0 * M_PI * 61.17;
    const double zx = 0.5 * (std::cos(w1 * s + phase) + std::cos(w2 * s - phase));
    const double zy = 0.5 * (std::sin(w1 * s + phase) - std::sin(w2 * s - phase));
    const double az = zx * 0.5 * options_.fov_horizontal_deg * deg;
    const double el = zy * 0.5 * options_.fov_vertical_deg * deg;
    *line = laser;
    return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }
  const int n = options_.lines;
  const long long per_scan = points_per_scan();
  const long long k = i % per_scan;
  const int ring = static_cast<int>(k % n);
  const long long column = k / n;
  const double az = -column * options_.horizontal_resolution_deg * deg;  // clockwise, as Velodyne
  const double el =
      (options_.vertical_min_deg +
       (n > 1 ? (options_.vertical_max_deg - options_.vertical_min_deg) * ring / (n - 1) : 0.0)) *
      deg;
  *line = ring;
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

LidarScan LidarSimulator::scan(double t0, Time start_time_of_t0, const PoseAt& pose_W_L,
                               const World& world, ScanGeometry* geometry) {
  if (geometry) *geometry = ScanGeometry{};
  const int n = points_per_scan();
  const double T = period();
  // Poses on a 1 ms grid, interpolated per point: exact trajectories are too slow to evaluate
  // 24,000 times a scan, and the interpolation error is far below a micrometre at these rates.
  const int steps = std::max(2, static_cast<int>(std::ceil(T / 1e-3)));
  std::vector<Eigen::Isometry3d> grid(static_cast<size_t>(steps) + 1);
  std::vector<Eigen::Quaterniond> grid_q(grid.size());
  for (int k = 0; k <= steps; ++k) {
    grid[static_cast<size_t>(k)] = pose_W_L(t0 + T * k / steps);
    grid_q[static_cast<size_t>(k)] = Eigen::Quaterniond(grid[static_cast<size_t>(k)].linear());
  }
  std::normal_distribution<double> noise(0.0, options_.range_noise_m);

  LidarScan scan;
  scan.start = start_time_of_t0;
  scan.points.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double offset = T * i / n;
    const double x = offset / T * steps;
    const int k = std::min(steps - 1, static_cast<int>(x));
    const double f = x - k;
    const Eigen::Isometry3d& A = grid[static_cast<size_t>(k)];
    const Eigen::Isometry3d& B = grid[static_cast<size_t>(k) + 1];
    const Eigen::Matrix3d R =
        grid_q[static_cast<size_t>(k)].slerp(f, grid_q[static_cast<size_t>(k) + 1]).toRotationMatrix();
    const Eigen::Vector3d origin = (1.0 - f) * A.translation() + f * B.translation();

    int line = 0;
    const Eigen::Vector3d d_L = direction(fired_ + i, &line);
    const Hit hit = world.cast(origin, R * d_L, options_.min_range_m, options_.max_range_m);
    if (!hit.valid()) continue;
    double range = hit.distance;
    if (options_.enable_noise) range += noise(rng_);
    if (range < options_.min_range_m || range > options_.max_range_m) continue;
    const Eigen::Vector3d p = range * d_L;
    const double incidence = std::abs(hit.normal.dot(R * d_L));
    LidarPoint point;
    point.x = static_cast<float>(p.x());
    point.y = static_cast<float>(p.y());
    point.z = static_cast<float>(p.z());
    point.intensity = static_cast<float>(255.0 * world.albedo(hit) * (0.3 + 0.7 * incidence));
    point.time_offset = static_cast<float>(offset);
    point.ring = static_cast<std::uint16_t>(line);
    scan.points.push_back(point);
    if (geometry) {
      geometry->normal_moment += hit.normal * hit.normal.transpose();
      ++geometry->returns;
    }
  }
  fired_ += n;
  return scan;
}

}  // namespace livgo::sim
