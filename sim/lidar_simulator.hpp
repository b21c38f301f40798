#pragma once
// LiDAR scans cast into the World: a Livox Avia-like non-repetitive rosette or a spinning
// multi-line sensor. Every point is cast from the sensor pose at its own firing time, so scans
// carry the motion distortion real ones do; points are reported in the LiDAR frame of their
// firing time, as a real sensor reports them.
#include <Eigen/Geometry>
#include <functional>
#include <random>

#include "core/config.hpp"
#include "core/lidar.hpp"
#include "sim/world.hpp"

namespace livgo::sim {

enum class LidarPattern { livox_avia, spinning };

struct LidarSimOptions {
  LidarPattern pattern = LidarPattern::livox_avia;
  double rate_hz = 10.0;
  // Livox rosette
  int points_per_scan = 24000;
  int lasers = 6;
  double fov_horizontal_deg = 70.4;
  double fov_vertical_deg = 77.2;
  // Spinning sensor (HDL-32E-like defaults)
  int lines = 32;
  double vertical_min_deg = -30.67;
  double vertical_max_deg = 10.67;
  double horizontal_resolution_deg = 0.2;
  // Both
  double min_range_m = 0.5;
  double max_range_m = 200.0;
  double range_noise_m = 0.02;
  bool enable_noise = true;

  void bind(ConfigSection& s);
};

// What a scan's surfaces constrain, from the true normals of its returns (world frame): the
// point-to-plane information of an ideal scan is sum(n n^T) / range_noise^2, so the smallest
// eigenvalue of sum(n n^T) over the return count is the share of returns that pin the weakest
// translation direction. About 0 in a plain corridor (along its axis), over flat ground (x, y)
// or beside a single wall (along it); 0.01-0.25 among buildings or trees (campus walk).
struct ScanGeometry {
  Eigen::Matrix3d normal_moment = Eigen::Matrix3d::Zero();
  long long returns = 0;
  struct Weakest {
    double share = 0.0;                                // 0 without returns
    Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit, world frame
  };
  Weakest weakest() const;
};

class LidarSimulator {
 public:
  // Pose of the LiDAR frame in the world at a time (seconds since the scenario start).
  using PoseAt = std::function<Eigen::Isometry3d(double t)>;

  LidarSimulator(const LidarSimOptions& options, std::uint64_t seed);

  double period() const { return 1.0 / options_.rate_hz; }
  int points_per_scan() const;

  // The scan fired over [t0, t0 + period()). scan.start is start_time_of_t0 (the caller's
  // clock for t0); offsets are seconds after it.
  // `geometry`, when given, receives the scan's ScanGeometry.
  LidarScan scan(double t0, Time start_time_of_t0, const PoseAt& pose_W_L, const World& world,
                 ScanGeometry* geometry = nullptr);

 private:
  // Unit direction (LiDAR frame) and line id of point i of the scan starting at t0.
  Eigen::Vector3d direction(long long global_index, int* line) const;

  LidarSimOptions options_;
  std::mt19937_64 rng_;
  long long fired_ = 0;  // points fired so far: the rosette never repeats across scans
};

}  // namespace livgo::sim
