#pragma once
// `livgo simulate`: one scenario in, one output folder out (log.bag, gnss.obs/nav,
// groundtruth.tum, scenario.yaml, livgo.yaml), written all-or-nothing through a StagedFolder.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/progress.hpp"
#include "sim/camera_simulator.hpp"
#include "sim/gnss_simulator.hpp"
#include "sim/imu_simulator.hpp"
#include "sim/lidar_simulator.hpp"
#include "sim/path_trajectory.hpp"

namespace livgo::sim {

struct ScenarioOptions {
  std::string world = "campus";  // campus | urban | uav | open
  double duration_s = 180.0;
  int seed = 1;
  double latitude_deg = 31.0256;  // geodetic origin of the ENU world frame
  double longitude_deg = 121.4420;
  double height_m = 12.0;
  std::string start_utc = "2024-06-24T08:20:00Z";
  // The GNSS receiver's clock (GPS time) minus the recorder's clock (bag stamps + leap
  // seconds), at the start and drifting by clock_drift_ppm: what the estimator's DTW must find.
  double gnss_time_offset_s = 0.12;
  double clock_drift_ppm = 2.0;
  double leap_seconds = 18.0;  // bag stamps are UTC-like
  bool imu = true, lidar = true, camera = true, gnss = true;
  // Camera illumination: triples [start_s, end_s, level]; level < 1 dims (ramps of 2 s).
  std::vector<double> illumination;
  int jpeg_quality = 85;
  double groundtruth_rate_hz = 100.0;
  // The timeline's lidar_degenerate: scans whose weakest translation direction is pinned by
  // less than this share of their returns (ScanGeometry, from the true surface normals). On
  // the campus walk degenerate scans (corridor, beside one facade) read 0-0.003 and scans
  // among buildings or trees 0.01-0.25; ground only reads 0.
  double weak_geometry_share = 0.005;

  void bind(ConfigSection& s);
};

struct ExtrinsicsOptions {
  Eigen::Matrix4d imu_T_lidar = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d imu_T_camera = Eigen::Matrix4d::Identity();
  Eigen::Vector3d lever_arm = Eigen::Vector3d(0.10, 0.05, 0.35);  // antenna in the IMU frame
  void bind(ConfigSection& s);
};

inline PathTrajectoryOptions world_route_trajectory() {
  PathTrajectoryOptions options;
  options.waypoints.clear();
  return options;
}

struct SimulationOptions {
  ScenarioOptions scenario;
  // No waypoints by default: the scenario world's own route. Set trajectory.waypoints to walk
  // another one through the same world.
  PathTrajectoryOptions trajectory = world_route_trajectory();
  ImuNoiseOptions imu;
  LidarSimOptions lidar;
  CameraSimOptions camera;
  GnssSimOptions gnss;
  ExtrinsicsOptions extrinsics;

  template <class Visitor>
  void for_each_section(Visitor&& visit) {
    visit("scenario", scenario);
    visit("trajectory", trajectory);
    visit("imu", imu);
    visit("lidar", lidar);
    visit("camera", camera);
    visit("gnss", gnss);
    visit("extrinsics", extrinsics);
  }
};

// The YAML of a built-in preset (config/sim/NAME.yaml, compiled in); throws livgo::Error
// listing the names when there is none.
const std::string& preset_text(const std::string& name);
std::vector<std::string> preset_names();

// Preset or file, then --set overrides; unknown keys are errors naming file and line.
SimulationOptions load_simulation_options(const std::string& preset, const std::string& file,
                                          const std::vector<std::string>& overrides);

struct SimulationSummary {
  std::string output_dir;
  size_t imu_samples = 0, lidar_scans = 0, lidar_points = 0, images = 0, gnss_epochs = 0;
  double wall_seconds = 0.0;
};

SimulationSummary simulate(const SimulationOptions& options, const std::string& output_dir,
                           bool replace_existing, Progress& progress, const CancelToken& cancel);

}  // namespace livgo::sim
