#include "core/rig.hpp"

namespace livgo {

void RigTopics::bind(ConfigSection& s) {
  s.field("imu", imu);
  s.field("lidar", lidar);
  s.field("lidar_type", lidar_type,
          EnumNames<LidarMessageType>{{"livox", LidarMessageType::livox},
                                      {"livox2", LidarMessageType::livox2},
                                      {"pointcloud2", LidarMessageType::pointcloud2}});
  s.field("camera", camera);
  s.field("gnss_meas", gnss_meas);
  s.field("gnss_ephem", gnss_ephem);
  s.field("gnss_glo_ephem", gnss_glo_ephem);
  s.field("gnss_iono", gnss_iono);
  s.field("gnss_fix", gnss_fix);
}

void RigTime::bind(ConfigSection& s) {
  s.field("bag_to_gps_s", bag_to_gps_s);
  s.field("gnss_header_clock", gnss_header_clock,
          EnumNames<GnssHeaderClock>{{"recorder", GnssHeaderClock::recorder},
                                     {"gps", GnssHeaderClock::gps}});
}

void RigImu::bind(ConfigSection& s) {
  s.field("gyro_noise", gyro_noise);
  s.field("accel_noise", accel_noise);
  s.field("gyro_bias_walk", gyro_bias_walk);
  s.field("accel_bias_walk", accel_bias_walk);
  s.field("accel_unit", accel_unit,
          EnumNames<AccelUnit>{{"auto", AccelUnit::automatic}, {"mps2", AccelUnit::mps2},
                               {"g", AccelUnit::g}});
}

void RigLidar::bind(ConfigSection& s) {
  s.field("imu_T_lidar", imu_T_lidar);
  s.field("blind_m", blind_m);
}

void RigCamera::bind(ConfigSection& s) {
  s.field("imu_T_camera", imu_T_camera);
  s.field("width", width);
  s.field("height", height);
  s.field("fx", fx);
  s.field("fy", fy);
  s.field("cx", cx);
  s.field("cy", cy);
  s.field("distortion", distortion);
}

void RigGnss::bind(ConfigSection& s) { s.field("lever_arm_guess", lever_arm_guess); }

void RigOptions::bind(ConfigSection& s) {
  s.section("topics", topics);
  s.section("time", time);
  s.section("imu", imu);
  s.section("lidar", lidar);
  s.section("camera", camera);
  s.section("gnss", gnss);
}

}  // namespace livgo
