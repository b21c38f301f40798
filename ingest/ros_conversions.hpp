#pragma once
// ROS1 messages -> core types: pure functions, no I/O, the inverse of rosmsg/bag_writer.cpp.
// Each returns nullopt when the message gives nothing usable (the reason in notes.rejected) and
// counts the parts it left out (non-finite points, unknown signals) in notes.removed: never a
// silently wrong value. These are the fuzzed decoding paths (fuzz/ingest_*_fuzz.cpp).
#include <ros/serialization.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "ingest/ros_wire_check.hpp"
#include "ingest/sensor_message.hpp"
#include "rosmsg/gnss_comm/GnssEphemMsg.h"
#include "rosmsg/gnss_comm/GnssGloEphemMsg.h"
#include "rosmsg/gnss_comm/GnssMeasMsg.h"
#include "rosmsg/gnss_comm/StampedFloat64Array.h"
#include "rosmsg/livox_ros_driver/CustomMsg.h"
#include "rosmsg/livox_ros_driver2/CustomMsg.h"

namespace livgo::ingest {

struct ConversionNotes {
  std::string rejected;                        // non-empty: the whole message was unusable
  std::map<std::string, std::size_t> removed;  // parts left out, by reason

  void remove(const std::string& reason, std::size_t n = 1) {
    if (n > 0) removed[reason] += n;
  }
};

// A ROS stamp of the recorder's clock as GPS time: stamp + bag_to_gps_s (RigTime).
Time gps_from_bag_stamp(const ros::Time& stamp, double bag_to_gps_s);
Time gps_from_bag_stamp_ns(std::int64_t unix_ns, double bag_to_gps_s);

// Livox CustomMsg: scan start = header.stamp, point time = offset_time (ns),
// intensity = reflectivity, ring = line, tag as is. Non-finite points are removed.
std::optional<LidarScan> lidar_from_livox(const livox_ros_driver::CustomMsg& msg,
                                          double bag_to_gps_s, ConversionNotes& notes);
std::optional<LidarScan> lidar_from_livox(const livox_ros_driver2::CustomMsg& msg,
                                          double bag_to_gps_s, ConversionNotes& notes);

// PointCloud2 with float x/y/z (any numeric type), intensity (or reflectivity), ring (or
// line/channel) and a per-point time field, by the names drivers use:
//   time (Velodyne, Hesai XT), t (Ouster), offset_time (Livox), timestamp (Hesai, Livox 2).
// Integer time fields are ns, floating ones seconds; relative to header.stamp, except
// `timestamp` values above 1e8 (absolute seconds) or 1e15 (absolute ns) in the recorder's clock.
// The scan starts at header.stamp, or at the earliest point when some point is earlier.
// A cloud without a time field gives every point offset 0 (counted: "no per-point time").
// Points with a non-finite value, a float64 value beyond float range or a time more than an
// hour from the stamp (a misread field) are removed (counted: "non-finite point").
std::optional<LidarScan> lidar_from_pointcloud2(const sensor_msgs::PointCloud2& msg,
                                                double bag_to_gps_s, ConversionNotes& notes);

// accel_scale multiplies linear_acceleration into m/s^2 (9.80665 for g).
std::optional<ImuSample> imu_from_ros(const sensor_msgs::Imu& msg, double bag_to_gps_s,
                                      double accel_scale, ConversionNotes& notes);

// Unit of raw accelerometer samples taken while (mostly) static: |mean| near 1 -> g, near 9.8
// -> m/s^2; nullopt when neither (moving start, no samples).
std::optional<AccelUnit> detect_accel_unit(const std::vector<Eigen::Vector3d>& raw_accel);
double accel_scale(AccelUnit unit);  // g -> 9.80665, otherwise 1

// mono8 / 8UC1, rgb8, bgr8 / 8UC3; rows repacked tightly.
std::optional<Image> image_from_ros(const sensor_msgs::Image& msg, double bag_to_gps_s,
                                    ConversionNotes& notes);
// JPEG or PNG (whatever OpenCV decodes), 8 bit; 1 channel -> mono8, 3/4 -> bgr8.
std::optional<Image> image_from_compressed(const sensor_msgs::CompressedImage& msg,
                                           double bag_to_gps_s, ConversionNotes& notes);

// gnss_comm messages (GPS time inside: no clock conversion).
std::optional<GnssEpoch> epoch_from_gnss_comm(const gnss_comm::GnssMeasMsg& msg,
                                              ConversionNotes& notes);
std::optional<rtk::KeplerEphemeris> ephemeris_from_gnss_comm(const gnss_comm::GnssEphemMsg& msg,
                                                             ConversionNotes& notes);
std::optional<rtk::GlonassEphemeris> glonass_ephemeris_from_gnss_comm(
    const gnss_comm::GnssGloEphemMsg& msg, ConversionNotes& notes);
// data = {alpha0..3, beta0..3}.
std::optional<IonoParameters> iono_from_gnss_comm(const gnss_comm::StampedFloat64Array& msg,
                                                  double bag_to_gps_s, ConversionNotes& notes);
std::optional<NavSatFix> fix_from_ros(const sensor_msgs::NavSatFix& msg, double bag_to_gps_s,
                                      ConversionNotes& notes);

// ROS1 wire bytes -> `msg`, checked against `layout` first (null: unchecked) so that roscpp
// sizes no array from a corrupt length; nullopt on success, otherwise what is wrong.
template <class Message>
std::optional<std::string> deserialize_checked(const RosWireLayout* layout,
                                               const std::uint8_t* data, std::size_t size,
                                               Message& msg) {
  if (layout) {
    if (auto why = layout->check(data, size)) return why;
  }
  try {
    // IStream only reads, but takes a mutable pointer.
    ros::serialization::IStream stream(const_cast<std::uint8_t*>(data),
                                       static_cast<std::uint32_t>(size));
    ros::serialization::deserialize(stream, msg);
  } catch (const std::bad_alloc&) {
    return std::string("length fields too large");
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

// The layout of the compiled message type's own definition (null if it could not be parsed).
template <class Message>
const RosWireLayout* compiled_layout() {
  static const std::optional<RosWireLayout> layout = RosWireLayout::parse(
      ros::message_traits::datatype<Message>(), ros::message_traits::definition<Message>());
  return layout ? &*layout : nullptr;
}

// ROS1 wire bytes -> message; nullopt when the bytes are short or inconsistent.
template <class Message>
std::optional<Message> deserialize_message(const std::uint8_t* data, std::size_t size) {
  Message msg;
  if (deserialize_checked(compiled_layout<Message>(), data, size, msg)) return std::nullopt;
  return msg;
}

}  // namespace livgo::ingest
