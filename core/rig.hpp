#pragma once
// The sensor rig as a user describes it from datasheets and calibration: which bag topics carry
// which sensor, how bag stamps relate to GPS time, extrinsics, intrinsics and noise densities.
// Ingest reads topics and time, the estimator reads the rest; the simulator writes one for
// every log it makes (never with its hidden truth, such as the true time offset or lever arm).
#include <Eigen/Core>
#include <string>

#include "core/config.hpp"

namespace livgo {

enum class LidarMessageType { livox, livox2, pointcloud2 };
enum class AccelUnit { automatic, mps2, g };

struct RigTopics {
  std::string imu = "/livox/avia/imu";
  std::string lidar = "/livox/avia/lidar";
  LidarMessageType lidar_type = LidarMessageType::livox;
  std::string camera = "/camera/color/image_raw/compressed";
  std::string gnss_meas = "/ublox_driver/range_meas";
  std::string gnss_ephem = "/ublox_driver/ephem";
  std::string gnss_glo_ephem = "/ublox_driver/glo_ephem";
  std::string gnss_iono = "/ublox_driver/iono_params";
  std::string gnss_fix = "/ublox_driver/receiver_lla";
  void bind(ConfigSection& s);
};

// The clock of the header stamps of NavSatFix and gnss_comm's iono messages. Drivers that
// publish in ROS time (nmea_navsat_driver, the simulator) stamp them in the recorder's clock,
// like every other topic; ublox_driver (M3DGR, GVINS) stamps them with the receiver's GPS time
// counted from the Unix epoch, to which bag_to_gps_s must not be added.
enum class GnssHeaderClock { recorder, gps };

struct RigTime {
  // Bag stamps (UTC or the recorder's clock) + this = GPS time. M3DGR: 18 s.
  double bag_to_gps_s = 18.0;
  GnssHeaderClock gnss_header_clock = GnssHeaderClock::recorder;
  void bind(ConfigSection& s);
};

struct RigImu {
  double gyro_noise = 2.4e-4;      // rad/s/sqrt(Hz)
  double accel_noise = 2.0e-3;     // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 1e-5;    // rad/s^2/sqrt(Hz)
  double accel_bias_walk = 2e-4;   // m/s^3/sqrt(Hz)
  AccelUnit accel_unit = AccelUnit::automatic;
  void bind(ConfigSection& s);
};

struct RigLidar {
  Eigen::Matrix4d imu_T_lidar = Eigen::Matrix4d::Identity();
  double blind_m = 0.5;
  void bind(ConfigSection& s);
};

struct RigCamera {
  Eigen::Matrix4d imu_T_camera = Eigen::Matrix4d::Identity();
  int width = 640, height = 480;
  double fx = 460.0, fy = 460.0, cx = 320.0, cy = 240.0;
  std::vector<double> distortion{0.0, 0.0, 0.0, 0.0};  // k1 k2 p1 p2 (radtan)
  void bind(ConfigSection& s);
};

struct RigGnss {
  // A first guess of the antenna position in the IMU frame; the alignment refines it.
  Eigen::Vector3d lever_arm_guess = Eigen::Vector3d::Zero();
  void bind(ConfigSection& s);
};

struct RigOptions {
  RigTopics topics;
  RigTime time;
  RigImu imu;
  RigLidar lidar;
  RigCamera camera;
  RigGnss gnss;
  void bind(ConfigSection& s);
};

}  // namespace livgo
